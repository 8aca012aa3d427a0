format: 1
name: backward
legs:
  A: [tilt_back, tilt_back]
  B: [extend, neutral]
  C: [tilt_back, tilt_back]
  D: [tilt_front, tilt_front]
steps:
- [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
- [1.0, 0.0, 0.0, 1.0, 0.5, 0.5, 0.5, 0.5, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: backward
  coefficients: {a: -1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [-0.004662015263519387, 0.00011081761529465836, 0.010289615980238837]
  std: [0.00015855559715464583, 0.00015410729699510926, 0.0016340359879365694]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-21T04:12:00.828+00:00'
  command: search
  source_gait: null
  evaluations: 588
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.03041824957967228
  round_rewards:
  - {before: 3.9630692454593175e-05, after: 0.03041824957967228}
