format: 1
name: right-robust3
legs:
  A: [extend, contract]
  B: [tilt_right, extend]
  C: [tilt_left, tilt_left]
  D: [tilt_right, tilt_right]
steps:
- [1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: right
  coefficients: {a: 0.0, b: -1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [-0.0005265567810427873, -0.003908700722137754, 0.012254604550580042]
  std: [0.00019875630259577476, 0.00021706975510917467, 0.0007829049760543665]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 15
  date: '2026-12-21T15:33:00.935+00:00'
  command: search
  source_gait: null
  evaluations: 351
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.026008860313605085
  round_rewards:
  - {before: -0.00023967402903757518, after: 0.026008860313605085}
