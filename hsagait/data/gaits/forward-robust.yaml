format: 1
name: forward-robust
legs:
  A: [tilt_back, tilt_back]
  B: [tilt_front, tilt_front]
  C: [extend, neutral]
  D: [tilt_front, tilt_front]
steps:
- [1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0]
- [1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.5, 0.5, 0.5, 0.5, 0.0, 1.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: forward
  coefficients: {a: 1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [0.004604311730809998, 0.0003672253087785348, -0.016322898287187592]
  std: [0.0002679252872970506, 9.896156925935392e-05, 0.0012477440303567825]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 14
  date: '2026-12-21T15:15:01.353+00:00'
  command: search
  source_gait: null
  evaluations: 354
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.02836302955816376
  round_rewards:
  - {before: -2.762020931118703e-05, after: 0.02836302955816376}
