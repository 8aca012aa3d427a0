format: 1
name: right
legs:
  A: [tilt_right, extend]
  B: [tilt_left, tilt_left]
  C: [contract, neutral]
  D: [tilt_left, contract]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0]
- [1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.5, 0.0, 1.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: right
  coefficients: {a: 0.0, b: -1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [-0.0001232152152598988, -0.0038921071816005503, -0.01289936259442712]
  std: [0.0002256947479911386, 0.00017391960920697396, 0.0014022708218424404]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-21T04:12:21.013+00:00'
  command: search
  source_gait: null
  evaluations: 588
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.02439631725296801
  round_rewards:
  - {before: -1.803207137442533e-05, after: 0.02439631725296801}
