format: 1
name: right
legs:
  A: [tilt_front, tilt_right]
  B: [contract, tilt_front]
  C: [tilt_left, tilt_left]
  D: [neutral, extend]
steps:
- [0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.5]
- [1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: right
  coefficients: {a: 0.0, b: -1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [-0.0016513708513094642, -0.0018047256745757675, 0.007849520959872435]
  std: [0.0001687870909774, 0.0002667210388852451, 0.0012215215545623233]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:05:10.259+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.015934481155169333
  round_rewards:
  - {before: -3.802523531862455e-05, after: 0.015934481155169333}
  log: logs/search-right-20261213-160458.jsonl
