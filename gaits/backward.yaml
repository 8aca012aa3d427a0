format: 1
name: backward
legs:
  A: [extend, contract]
  B: [tilt_back, extend]
  C: [tilt_front, contract]
  D: [tilt_back, tilt_front]
steps:
- [1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0]
- [0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: backward
  coefficients: {a: -1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [-0.005514607779112601, 0.0012287003258389544, -0.002979136794174888]
  std: [0.0003251660622802755, 0.00020816065000422044, 0.0015856792483657106]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:10:27.807+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.031891918117860005
  round_rewards:
  - {before: 6.599574691979555e-05, after: 0.031891918117860005}
  log: logs/search-backward-20261213-161024.jsonl
