format: 1
name: forward
legs:
  A: [tilt_right, neutral]
  B: [tilt_right, contract]
  C: [tilt_front, extend]
  D: [extend, contract]
steps:
- [1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: forward
  coefficients: {a: 1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [0.0014100380031402324, 0.0006825886676982481, 0.00566066590023306]
  std: [0.0001075631929916324, 8.92610898348407e-05, 0.0005554204885602861]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:31:16.135+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.010090078361268197
  round_rewards:
  - {before: 4.113344712442929e-05, after: 0.010090078361268197}
  log: logs/search-forward-20261213-163109.jsonl
