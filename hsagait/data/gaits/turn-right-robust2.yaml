format: 1
name: turn-right-robust2
legs:
  A: [tilt_right, tilt_front]
  B: [tilt_front, tilt_left]
  C: [contract, neutral]
  D: [tilt_right, tilt_back]
steps:
- [1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0]
- [0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.5, 1.0, 0.0, 0.0, 1.0]
- [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
step_delay: 0.1
reward:
  preset: turn-right
  coefficients: {a: 0.0, b: 0.0, c: -1.0, d: -0.1, e: -0.1, f: 0.0}
velocity:
  mean: [0.00040681378693609263, -0.0005573032475312757, -0.04146808968862465]
  std: [7.446430499247791e-05, 5.8686682116490347e-05, 0.0011940649262613993]
  cycles: 5
  repeats: 3
  step_delay: 0.1
provenance:
  robot: sim
  seed: 24
  date: '2026-12-21T16:53:35.475+00:00'
  command: search
  source_gait: null
  evaluations: 498
  rounds: 3
  method: model
  cycles_per_evaluation: 1
  search_reward: 0.04018352585148563
  round_rewards:
  - {before: 7.295109614403903e-05, after: 0.04018352585148563}
