format: 1
name: backward
legs:
  A: [tilt_back, extend]
  B: [extend, tilt_back]
  C: [contract, tilt_front]
  D: [tilt_front, contract]
steps:
- [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
- [1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: backward
  coefficients: {a: -1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [-0.004234038609457648, -0.00017526492991353746, 0.0076586730938081]
  std: [9.741675597767936e-05, 5.372531594573434e-05, 0.0016836596171185408]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:57:29.021+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.025283686996265688
  round_rewards:
  - {before: 9.0929585378624e-05, after: 0.025283686996265688}
  log: gaits/logs/search-backward-20261213-165723.jsonl
