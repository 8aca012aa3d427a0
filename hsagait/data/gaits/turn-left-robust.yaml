format: 1
name: turn-left-robust
legs:
  A: [tilt_right, tilt_right]
  B: [tilt_front, tilt_left]
  C: [tilt_left, contract]
  D: [contract, neutral]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0]
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.5, 0.5, 0.5, 0.5]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-left
  coefficients: {a: 0.0, b: 0.0, c: 1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [0.0012083995636960963, 0.0009049485040654049, 0.044084359542965974]
  std: [0.00030195687969498806, 0.00023506499560000386, 0.0022161241920651098]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 18
  date: '2026-12-21T15:18:15.936+00:00'
  command: search
  source_gait: null
  evaluations: 372
  rounds: 3
  method: model
  cycles_per_evaluation: 1
  search_reward: 0.04500031512026423
  round_rewards:
  - {before: 0.0002634957976836921, after: 0.04500031512026423}
