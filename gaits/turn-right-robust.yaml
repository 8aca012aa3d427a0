format: 1
name: turn-right-robust
legs:
  A: [tilt_right, tilt_right]
  B: [tilt_left, tilt_left]
  C: [contract, neutral]
  D: [tilt_right, contract]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.5, 0.0, 1.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-right
  coefficients: {a: 0.0, b: 0.0, c: -1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.00015590929922610586, -0.0016487309033111697, -0.039442936053286935]
  std: [0.0009580445976608665, 0.00047538061087586657, 0.006611248776518769]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 13
  date: '2026-12-21T15:16:08.532+00:00'
  command: search
  source_gait: null
  evaluations: 380
  rounds: 3
  method: model
  cycles_per_evaluation: 1
  search_reward: 0.04010353816033117
  round_rewards:
  - {before: -0.00014229410185147246, after: 0.04010353816033117}
  log: gaits/logs/search-turn-right-20261221-151433-645.jsonl
