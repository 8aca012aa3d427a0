format: 1
name: forward
legs:
  A: [tilt_right, tilt_front]
  B: [contract, tilt_left]
  C: [tilt_back, contract]
  D: [tilt_front, tilt_left]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
- [0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: forward
  coefficients: {a: 1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [0.0015451836841197475, -0.0006323121227331347, 0.0026887898680305698]
  std: [0.00020338309716273287, 6.125932961329756e-05, 0.0010690243475717863]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:57:26.355+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.012427845229440796
  round_rewards:
  - {before: -0.00013320100055682949, after: 0.012427845229440796}
  log: gaits/logs/search-forward-20261213-165723.jsonl
