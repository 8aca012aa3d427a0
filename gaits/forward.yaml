format: 1
name: forward
legs:
  A: [tilt_back, tilt_front]
  B: [contract, tilt_left]
  C: [tilt_back, contract]
  D: [neutral, neutral]
steps:
- [1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.5, 0.5, 0.5, 0.5]
- [0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.5, 0.5, 0.5, 0.5]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: forward
  coefficients: {a: 1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [0.0023459257938008454, -0.0015001004568033095, -0.010042161816561484]
  std: [9.302063490385677e-05, 4.4498882383593974e-05, 0.0010073229211282782]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:10:25.979+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.01747442459786287
  round_rewards:
  - {before: -0.00012529832134542047, after: 0.01747442459786287}
  log: logs/search-forward-20261213-161024.jsonl
