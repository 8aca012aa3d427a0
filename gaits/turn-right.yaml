format: 1
name: turn-right
legs:
  A: [tilt_left, tilt_right]
  B: [contract, extend]
  C: [tilt_front, tilt_left]
  D: [contract, extend]
steps:
- [0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0]
- [1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-right
  coefficients: {a: 0.0, b: 0.0, c: -1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.0016714997192913013, -0.0007948336828499363, -0.0428683553623347]
  std: [6.082130763197981e-05, 5.781463761118315e-05, 0.0008187837898426933]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:10:33.287+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 1
  search_reward: 0.03783163027187849
  round_rewards:
  - {before: 8.70384660940932e-05, after: 0.03783163027187849}
  log: logs/search-turn-right-20261213-161024.jsonl
