format: 1
name: left-robust
legs:
  A: [tilt_right, tilt_right]
  B: [tilt_left, tilt_left]
  C: [extend, neutral]
  D: [tilt_left, extend]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0]
- [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.5, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: left
  coefficients: {a: 0.0, b: 1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [0.0002099942005606492, 0.004003879926704402, 0.01986208949629263]
  std: [0.0002094804244561426, 0.00038319081567211345, 0.0012030408263172944]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 13
  date: '2026-12-21T15:31:24.263+00:00'
  command: search
  source_gait: null
  evaluations: 524
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.025777145591144753
  round_rewards:
  - {before: -0.00014400110109870985, after: 0.025777145591144753}
  log: gaits/logs/search-left-20261221-153032-198.jsonl
