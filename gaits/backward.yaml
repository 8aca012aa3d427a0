format: 1
name: backward
legs:
  A: [tilt_left, tilt_back]
  B: [tilt_right, tilt_back]
  C: [tilt_front, tilt_front]
  D: [contract, extend]
steps:
- [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0]
- [1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: backward
  coefficients: {a: -1.0, b: 0.0, c: 0.0, d: 0.0, e: -0.1, f: -0.1}
velocity:
  mean: [-0.0019095700881666688, -0.0014633418591906452, -0.02600503523352935]
  std: [0.00024833742207074565, 0.00010269105725010525, 0.005403652667544645]
  cycles: 10
  repeats: 5
  step_delay: 0.1
provenance:
  robot: sim
  seed: 0
  date: '2026-12-13T16:05:05.032+00:00'
  command: search
  source_gait: null
  evaluations: 196
  rounds: 1
  cycles_per_evaluation: 3
  search_reward: 0.013989030855520484
  round_rewards:
  - {before: -0.0001235850128061808, after: 0.013989030855520484}
  log: logs/search-backward-20261213-160458.jsonl
