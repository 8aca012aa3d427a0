format: 1
name: right
legs:
  A: [extend, contract]
  B: [tilt_right, tilt_left]
  C: [tilt_left, tilt_right]
  D: [tilt_right, tilt_left]
steps:
- [1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: right
  coefficients: {a: 0.0, b: -1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [0.0001561659913599018, -0.004347982607482303, 0.016904468933524913]
  std: [0.00018700279242292572, 0.0004842789707299979, 0.0058008193977925485]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:10:31.347+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.028123990341276644
  round_rewards:
  - {before: -0.00022700129655280852, after: 0.028123990341276644}
  log: logs/search-right-20261213-161024.jsonl
