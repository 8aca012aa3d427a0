format: 1
name: turn-left
legs:
  A: [tilt_left, tilt_left]
  B: [extend, tilt_right]
  C: [tilt_front, extend]
  D: [tilt_left, tilt_left]
steps:
- [0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0]
- [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-left
  coefficients: {a: 0.0, b: 0.0, c: 1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [0.0007209906859713155, 0.00016513302303112665, 0.03345471463273538]
  std: [0.0005580146359631916, 0.00018489428990322508, 0.0028689417819110397]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-21T04:12:28.998+00:00'
  command: search
  source_gait: null
  evaluations: 588
  rounds: 3
  method: model
  cycles_per_evaluation: 1
  search_reward: 0.03851994585914984
  round_rewards:
  - {before: -0.0005470179245831209, after: 0.03851994585914984}
