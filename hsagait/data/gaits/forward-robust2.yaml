format: 1
name: forward-robust2
legs:
  A: [tilt_back, contract]
  B: [tilt_front, extend]
  C: [tilt_back, neutral]
  D: [tilt_front, tilt_back]
steps:
- [1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
- [0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.5, 0.5, 0.5, 0.5, 1.0, 0.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: forward
  coefficients: {a: 1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [0.004504933360526065, -8.32675930847174e-05, 0.0014961202872397553]
  std: [0.00033180823229143886, 0.0001768767782620497, 0.0016028944580155048]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 12
  date: '2026-12-21T15:13:28.777+00:00'
  command: search
  source_gait: null
  evaluations: 588
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.029612438885281978
  round_rewards:
  - {before: 0.0014017757222625211, after: 0.029612438885281978}
