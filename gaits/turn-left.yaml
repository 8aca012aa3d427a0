format: 1
name: turn-left
legs:
  A: [tilt_back, extend]
  B: [extend, tilt_left]
  C: [tilt_right, tilt_left]
  D: [tilt_front, tilt_back]
steps:
- [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0]
- [1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-left
  coefficients: {a: 0.0, b: 0.0, c: 1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.0027784534400579416, -0.0017189833505718833, 0.042128641957650904]
  std: [0.0002507155725997655, 0.00034799797026423957, 0.0038730784322684453]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:10:32.331+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 1
  search_reward: 0.04275756759457318
  round_rewards:
  - {before: -0.0002198587985046668, after: 0.04275756759457318}
  log: logs/search-turn-left-20261213-161024.jsonl
