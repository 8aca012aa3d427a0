format: 1
name: turn-right
legs:
  A: [tilt_right, extend]
  B: [tilt_left, tilt_right]
  C: [contract, tilt_front]
  D: [tilt_back, neutral]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0]
- [1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.5, 0.5, 0.5, 0.5]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-right
  coefficients: {a: 0.0, b: 0.0, c: -1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.0008092507994090378, -0.0031161120952571736, -0.047943598657455226]
  std: [0.00019184672654976362, 6.814982317359599e-05, 0.0011749356523469325]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:05:12.843+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 1
  search_reward: 0.05916109124981956
  round_rewards:
  - {before: 8.752998198311172e-06, after: 0.05916109124981956}
  log: logs/search-turn-right-20261213-160458.jsonl
