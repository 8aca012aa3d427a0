format: 1
name: forward
legs:
  A: [tilt_back, tilt_back]
  B: [tilt_front, extend]
  C: [extend, neutral]
  D: [tilt_front, extend]
steps:
- [1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0]
- [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.5, 0.5, 0.5, 0.5, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: forward
  coefficients: {a: 1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [0.004064219088584245, 0.0008750410219415923, -0.005300973645356884]
  std: [0.00015501887712580408, 0.00017921128119593996, 0.000966323130869453]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-21T04:11:49.689+00:00'
  command: search
  source_gait: null
  evaluations: 588
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.026167487764343703
  round_rewards:
  - {before: -7.327802904753353e-05, after: 0.026167487764343703}
