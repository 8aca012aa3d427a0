format: 1
name: left-robust
legs:
  A: [tilt_left, extend]
  B: [extend, contract]
  C: [tilt_left, tilt_left]
  D: [tilt_right, tilt_right]
steps:
- [0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: left
  coefficients: {a: 0.0, b: 1.0, c: 0.0, d: -0.1, e: 0.0, f: -0.1}
velocity:
  mean: [-0.00016961802546007279, 0.00472702531396487, -0.015243899747326583]
  std: [5.996636953881313e-05, 0.0001619323784014301, 0.0004592157635425588]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 15
  date: '2026-12-21T15:32:46.875+00:00'
  command: search
  source_gait: null
  evaluations: 499
  rounds: 3
  method: model
  cycles_per_evaluation: 3
  search_reward: 0.028783139034047025
  round_rewards:
  - {before: 0.00020945681926312854, after: 0.028783139034047025}
