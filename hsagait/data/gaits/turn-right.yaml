format: 1
name: turn-right
legs:
  A: [contract, neutral]
  B: [tilt_left, tilt_front]
  C: [tilt_back, tilt_left]
  D: [tilt_back, contract]
steps:
- [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-right
  coefficients: {a: 0.0, b: 0.0, c: -1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.00010469909546451201, -0.00025384761761539944, -0.03444248186382569]
  std: [8.60171641907418e-05, 7.336184187615095e-05, 0.0004465601591752573]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-21T04:12:37.340+00:00'
  command: search
  source_gait: null
  evaluations: 588
  rounds: 3
  method: model
  cycles_per_evaluation: 1
  search_reward: 0.03606308101959296
  round_rewards:
  - {before: 0.0003373526830984185, after: 0.03606308101959296}
