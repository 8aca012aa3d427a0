format: 1
name: left
legs:
  A: [tilt_back, tilt_front]
  B: [extend, neutral]
  C: [extend, contract]
  D: [contract, tilt_right]
steps:
- [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0]
- [0.0, 1.0, 1.0, 0.0, 0.5, 0.5, 0.5, 0.5, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: left
  coefficients: {a: 0.0, b: 1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [0.0002640733385212071, 0.0018192486952674826, -0.009698982942769083]
  std: [0.00012120102282224097, 9.061535043541063e-05, 0.0009336950755384046]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:57:31.587+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.010420622234635626
  round_rewards:
  - {before: -2.1569889092494244e-05, after: 0.010420622234635626}
  log: gaits/logs/search-left-20261213-165723.jsonl
