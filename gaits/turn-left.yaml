format: 1
name: turn-left
legs:
  A: [extend, tilt_left]
  B: [tilt_left, extend]
  C: [tilt_left, tilt_front]
  D: [tilt_back, tilt_right]
steps:
- [1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0]
- [0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-left
  coefficients: {a: 0.0, b: 0.0, c: 1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.0010927227047204345, 0.001515931420837257, 0.026478816134113858]
  std: [0.00012189341398409613, 0.0001756246488721434, 0.0025405730492397993]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:57:35.968+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 1
  search_reward: 0.04085377733269553
  round_rewards:
  - {before: -0.000580802719982773, after: 0.04085377733269553}
  log: gaits/logs/search-turn-left-20261213-165723.jsonl
