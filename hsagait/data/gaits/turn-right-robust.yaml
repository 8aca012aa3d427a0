format: 1
name: turn-right-robust
legs:
  A: [tilt_front, tilt_right]
  B: [tilt_left, tilt_left]
  C: [contract, neutral]
  D: [tilt_right, contract]
steps:
- [0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.5, 0.0, 1.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-right
  coefficients: {a: 0.0, b: 0.0, c: -1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [0.0010878504019887563, -0.000905687934571841, -0.04099060610993141]
  std: [0.0001352939981446385, 0.00021153540854673854, 0.0012350953264255826]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 30
  date: '2026-12-21T16:59:46.114+00:00'
  command: search
  source_gait: null
  evaluations: 500
  rounds: 3
  method: model
  cycles_per_evaluation: 1
  search_reward: 0.04157290179022606
  round_rewards:
  - {before: 0.00018476991269443977, after: 0.04157290179022606}
