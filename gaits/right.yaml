format: 1
name: right
legs:
  A: [extend, contract]
  B: [contract, tilt_left]
  C: [tilt_left, tilt_back]
  D: [tilt_right, tilt_left]
steps:
- [1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: right
  coefficients: {a: 0.0, b: -1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [-0.0009414553050326454, -0.0035999858853071817, 0.009822554983646273]
  std: [0.00011595707682796879, 7.786824782475958e-05, 0.0007846706023959934]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:31:38.735+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.0226487771385827
  round_rewards:
  - {before: 0.00015640019416574686, after: 0.0226487771385827}
  log: logs/search-right-20261213-163109.jsonl
