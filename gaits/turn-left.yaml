format: 1
name: turn-left
legs:
  A: [tilt_left, extend]
  B: [extend, neutral]
  C: [tilt_right, tilt_left]
  D: [tilt_front, contract]
steps:
- [0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0]
- [1.0, 0.0, 1.0, 0.0, 0.5, 0.5, 0.5, 0.5, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-left
  coefficients: {a: 0.0, b: 0.0, c: 1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.001852092325623445, -0.001628713008984162, 0.028037694262740463]
  std: [0.0005310922933595629, 0.00017411548939516688, 0.002574930680840748]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:31:44.805+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 1
  search_reward: 0.033885712515762
  round_rewards:
  - {before: -0.00036620185597086225, after: 0.033885712515762}
  log: logs/search-turn-left-20261213-163109.jsonl
