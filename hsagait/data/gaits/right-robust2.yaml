format: 1
name: right-robust2
legs:
  A: [tilt_right, tilt_right]
  B: [tilt_left, tilt_left]
  C: [tilt_right, tilt_right]
  D: [extend, neutral]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0]
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: right
  coefficients: {a: 0.0, b: -1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [0.00029974657369082996, -0.005244095681861836, -0.017071350213466847]
  std: [1.9267657453640968e-05, 0.00020289916245410207, 0.001017155112060422]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 25
  date: '2026-12-21T16:54:33.091+00:00'
  command: search
  source_gait: null
  evaluations: 474
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.03093948690436881
  round_rewards:
  - {before: -0.0001731723097293106, after: 0.03093948690436881}
