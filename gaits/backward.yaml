format: 1
name: backward
legs:
  A: [tilt_back, extend]
  B: [extend, tilt_back]
  C: [tilt_back, tilt_front]
  D: [tilt_front, contract]
steps:
- [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
- [1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: backward
  coefficients: {a: -1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [-0.004296785179748584, -0.0005558634793534733, -0.0024659919249273177]
  std: [0.00027781659681991197, 0.000114130616989754, 0.0017001439544825792]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:31:23.634+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.029707161845243378
  round_rewards:
  - {before: -8.302204062717374e-05, after: 0.029707161845243378}
  log: logs/search-backward-20261213-163109.jsonl
