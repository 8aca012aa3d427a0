format: 1
name: left
legs:
  A: [tilt_right, tilt_left]
  B: [contract, extend]
  C: [tilt_right, tilt_left]
  D: [tilt_left, extend]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0]
- [0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: left
  coefficients: {a: 0.0, b: 1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [0.0005486861990171286, 0.004103546674646208, -0.019887768226243153]
  std: [6.208011792469087e-05, 2.2038810104926688e-05, 0.0007400753451976471]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:31:29.879+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.023995848230301407
  round_rewards:
  - {before: -0.00017733119729734266, after: 0.023995848230301407}
  log: logs/search-left-20261213-163109.jsonl
