format: 1
name: left
legs:
  A: [tilt_left, extend]
  B: [extend, tilt_left]
  C: [tilt_left, extend]
  D: [tilt_right, tilt_left]
steps:
- [0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: left
  coefficients: {a: 0.0, b: 1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [0.0007649747117909531, 0.004265180693222656, -0.012854222523886188]
  std: [0.00023573882900780835, 0.00015470153095738348, 0.002643617328641825]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:05:07.807+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.03436878212077916
  round_rewards:
  - {before: -4.243692391438424e-06, after: 0.03436878212077916}
  log: logs/search-left-20261213-160458.jsonl
