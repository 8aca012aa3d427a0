format: 1
name: right
legs:
  A: [extend, contract]
  B: [contract, tilt_left]
  C: [neutral, tilt_right]
  D: [tilt_right, tilt_front]
steps:
- [1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.5, 0.5, 0.5, 0.5, 1.0, 1.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: right
  coefficients: {a: 0.0, b: -1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [-0.00011137634675722918, -0.003379202691118864, 0.010036801867537857]
  std: [0.00010112890251872926, 0.000205870845730153, 0.0009465664878186018]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:57:34.062+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.019277465117411033
  round_rewards:
  - {before: -4.1155975989550925e-05, after: 0.019277465117411033}
  log: gaits/logs/search-right-20261213-165723.jsonl
