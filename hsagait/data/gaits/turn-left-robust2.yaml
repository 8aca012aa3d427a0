format: 1
name: turn-left-robust2
legs:
  A: [tilt_back, tilt_left]
  B: [tilt_back, tilt_right]
  C: [contract, neutral]
  D: [tilt_left, tilt_front]
steps:
- [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0]
- [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5, 0.0, 1.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-left
  coefficients: {a: 0.0, b: 0.0, c: 1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.0011869775869809203, 0.00048700522071235897, 0.04323269379268465]
  std: [0.00015679190869610145, 0.0002377664422565673, 0.0023292343558244826]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 12
  date: '2026-12-21T15:14:30.367+00:00'
  command: search
  source_gait: null
  evaluations: 403
  rounds: 3
  method: model
  cycles_per_evaluation: 1
  search_reward: 0.044529908655666424
  round_rewards:
  - {before: 0.00033334177785553467, after: 0.044529908655666424}
