format: 1
name: left-robust2
legs:
  A: [tilt_right, contract]
  B: [tilt_left, neutral]
  C: [tilt_right, neutral]
  D: [tilt_left, extend]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0]
- [0.0, 1.0, 0.0, 1.0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: left
  coefficients: {a: 0.0, b: 1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [0.00044750638156521835, 0.00420288325131006, 0.0037732898762924925]
  std: [0.00011183920164780575, 0.0001558597676845768, 0.0005187873215983573]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 27
  date: '2026-12-21T16:56:43.846+00:00'
  command: search
  source_gait: null
  evaluations: 355
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.027615213749164744
  round_rewards:
  - {before: -0.00010701045401112456, after: 0.027615213749164744}
