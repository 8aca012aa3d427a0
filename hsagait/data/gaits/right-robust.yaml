format: 1
name: right-robust
legs:
  A: [extend, contract]
  B: [tilt_right, extend]
  C: [tilt_left, tilt_front]
  D: [tilt_right, extend]
steps:
- [1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: right
  coefficients: {a: 0.0, b: -1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [-0.00020677779036142185, -0.0033206872089847077, 0.0004383646203954747]
  std: [0.0005533932392774578, 0.0007558460778718056, 0.014910675972149498]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 28
  date: '2026-12-21T16:58:01.508+00:00'
  command: search
  source_gait: null
  evaluations: 494
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.0234778298824071
  round_rewards:
  - {before: 4.1614601082883986e-05, after: 0.0234778298824071}
