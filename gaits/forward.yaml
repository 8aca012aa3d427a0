format: 1
name: forward
legs:
  A: [tilt_right, tilt_front]
  B: [tilt_front, extend]
  C: [tilt_back, tilt_left]
  D: [tilt_left, tilt_back]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0]
- [0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: forward
  coefficients: {a: 1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [0.002509340260275419, 0.0020445200789889232, -0.00010194523555483673]
  std: [0.0004384167280267547, 0.00040051969190925163, 0.0038666877818024094]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:05:02.423+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.030772975416918574
  round_rewards:
  - {before: 0.00010032936898224144, after: 0.030772975416918574}
  log: logs/search-forward-20261213-160458.jsonl
