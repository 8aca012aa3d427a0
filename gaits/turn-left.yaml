format: 1
name: turn-left
legs:
  A: [tilt_back, extend]
  B: [tilt_right, contract]
  C: [contract, tilt_back]
  D: [tilt_front, tilt_back]
steps:
- [1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
- [1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-left
  coefficients: {a: 0.0, b: 0.0, c: 1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [-0.002147740436492368, -2.4423683765936395e-05, 0.04525452589925792]
  std: [0.00015788499321710102, 0.0003533509000733894, 0.0020847498316213815]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:05:11.580+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 1
  search_reward: 0.059667260271783214
  round_rewards:
  - {before: -0.00016718907081074956, after: 0.059667260271783214}
  log: logs/search-turn-left-20261213-160458.jsonl
