format: 1
name: left
legs:
  A: [contract, tilt_left]
  B: [tilt_right, tilt_right]
  C: [tilt_left, extend]
  D: [tilt_right, tilt_right]
steps:
- [0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: left
  coefficients: {a: 0.0, b: 1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [0.0001741037276083462, 0.003356259960929682, -0.0008733419608237813]
  std: [7.767991467910146e-05, 0.0002867807362672383, 0.0011073077684033473]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-21T04:12:11.223+00:00'
  command: search
  source_gait: null
  evaluations: 588
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.025914966259591762
  round_rewards:
  - {before: -2.6099404096518395e-05, after: 0.025914966259591762}
