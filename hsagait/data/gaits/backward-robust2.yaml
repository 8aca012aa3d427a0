format: 1
name: backward-robust2
legs:
  A: [extend, contract]
  B: [tilt_back, tilt_back]
  C: [tilt_front, tilt_front]
  D: [tilt_back, tilt_back]
steps:
- [1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0]
- [0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: backward
  coefficients: {a: -1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [-0.004285541535310207, -0.001084493051049923, -0.0011184559337342156]
  std: [0.0006479821207718507, 8.90774170018912e-05, 0.0029167588192694173]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 16
  date: '2026-12-21T15:16:39.396+00:00'
  command: search
  source_gait: null
  evaluations: 467
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.026746010959794307
  round_rewards:
  - {before: -0.00022739989033565084, after: 0.026746010959794307}
