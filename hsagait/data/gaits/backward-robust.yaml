format: 1
name: backward-robust
legs:
  A: [extend, neutral]
  B: [tilt_back, extend]
  C: [tilt_front, tilt_front]
  D: [tilt_back, extend]
steps:
- [1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: backward
  coefficients: {a: -1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [-0.00333049409127196, -0.0005182240383539944, -0.00886365387091314]
  std: [0.0003546504141699484, 0.00018873780055772953, 0.0013019100104471153]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 12
  date: '2026-12-21T15:13:42.032+00:00'
  command: search
  source_gait: null
  evaluations: 379
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.024219386024080122
  round_rewards:
  - {before: -0.001558764200588425, after: 0.024219386024080122}
