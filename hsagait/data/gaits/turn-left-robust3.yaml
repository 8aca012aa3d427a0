format: 1
name: turn-left-robust3
legs:
  A: [tilt_right, contract]
  B: [contract, neutral]
  C: [tilt_left, tilt_left]
  D: [tilt_right, tilt_right]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 1.0, 0.5, 0.5, 0.5, 0.5, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-left
  coefficients: {a: 0.0, b: 0.0, c: 1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.0001267537414004379, -0.0011696573117341634, 0.03387683885797787]
  std: [0.000199302278719498, 0.00022880794656881807, 0.002142155040562724]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 13
  date: '2026-12-21T15:31:55.282+00:00'
  command: search
  source_gait: null
  evaluations: 588
  rounds: 3
  method: model
  cycles_per_evaluation: 1
  search_reward: 0.038363345083085275
  round_rewards:
  - {before: 5.213941333807909e-05, after: 0.038363345083085275}
