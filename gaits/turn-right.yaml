format: 1
name: turn-right
legs:
  A: [tilt_right, extend]
  B: [extend, contract]
  C: [neutral, neutral]
  D: [tilt_back, tilt_left]
steps:
- [1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.5, 0.5, 0.5, 0.5, 1.0, 0.0, 0.0, 1.0]
- [1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.5, 0.5, 0.5, 0.5, 0.0, 0.0, 1.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-right
  coefficients: {a: 0.0, b: 0.0, c: -1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [0.0007046115479082435, -0.002595031239695774, -0.02108176688201567]
  std: [0.00023198861552973675, 0.00028594201778258294, 0.00235048157197404]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:57:37.950+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 1
  search_reward: 0.026174278236966452
  round_rewards:
  - {before: 0.0003541674803115431, after: 0.026174278236966452}
  log: gaits/logs/search-turn-right-20261213-165723.jsonl
