format: 1
name: turn-right-robust3
legs:
  A: [tilt_back, tilt_left]
  B: [tilt_back, tilt_right]
  C: [tilt_right, tilt_front]
  D: [contract, extend]
steps:
- [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0]
- [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-right
  coefficients: {a: 0.0, b: 0.0, c: -1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.0007305301727277662, -0.0007365346760679921, -0.03881384635179623]
  std: [1.4261877655273186e-05, 9.508450251426856e-05, 0.00394489072235122]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 20
  date: '2026-12-21T15:36:48.748+00:00'
  command: search
  source_gait: null
  evaluations: 354
  rounds: 3
  method: model
  cycles_per_evaluation: 1
  search_reward: 0.03918423490293124
  round_rewards:
  - {before: -0.0002690076517459255, after: 0.03918423490293124}
