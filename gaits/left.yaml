format: 1
name: left
legs:
  A: [contract, tilt_front]
  B: [extend, contract]
  C: [tilt_left, neutral]
  D: [tilt_right, tilt_back]
steps:
- [0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.5, 0.5, 0.5, 0.5, 1.0, 0.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: left
  coefficients: {a: 0.0, b: 1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [-0.0008506290172020925, 0.002962149705120231, -0.00968818576256181]
  std: [0.00013114190256152165, 0.00017158505909282436, 0.0012792184424902907]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:10:29.556+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.0202646590081374
  round_rewards:
  - {before: 0.00019029938328438096, after: 0.0202646590081374}
  log: logs/search-left-20261213-161024.jsonl
