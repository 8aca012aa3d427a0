format: 1
name: turn-right
legs:
  A: [extend, extend]
  B: [contract, tilt_back]
  C: [tilt_left, tilt_right]
  D: [tilt_left, tilt_left]
steps:
- [1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0]
- [1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-right
  coefficients: {a: 0.0, b: 0.0, c: -1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [0.0003328252211931385, 9.789446443248566e-05, -0.007942257120828185]
  std: [8.738332661258501e-05, 4.386984541289969e-05, 0.0015908840863600967]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:31:50.939+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 1
  search_reward: 0.018162738591689993
  round_rewards:
  - {before: 0.00021077586377576748, after: 0.018162738591689993}
  log: logs/search-turn-right-20261213-163109.jsonl
