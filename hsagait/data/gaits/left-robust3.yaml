format: 1
name: left-robust3
legs:
  A: [tilt_left, neutral]
  B: [tilt_right, neutral]
  C: [tilt_left, extend]
  D: [tilt_right, contract]
steps:
- [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: left
  coefficients: {a: 0.0, b: 1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [-0.00030383350807009613, 0.004267918097760898, -0.00820656269182285]
  std: [7.010722718393225e-05, 0.00010703492124529724, 0.0038326593722305927]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 28
  date: '2026-12-21T16:57:49.986+00:00'
  command: search
  source_gait: null
  evaluations: 529
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.029158277263018673
  round_rewards:
  - {before: -4.990705541230312e-05, after: 0.029158277263018673}
