# The two changes behind the defaults, apart and together: the cost of explaining the service
# (V_a(a8): the previous -1.5, now -5) x how Q_A acts in the After test (the literal softmax at
# its learned temperatures, now greedy). Twenty seeds, full protocol. Run with
#   ucql sweep scenarios/sweeps/paper_lobby_after_policy.yaml --workers 2
# docs/reward_design.md reads the result; paper_lobby_heldout.yaml checks it on fresh seeds.
name: paper_lobby_after_policy
description: >-
  V_a(a8) in {-1.5, -5} x After policy in {softmax, greedy}, seeds 0-19, full protocol:
  every seed's After accuracy, N_u and N_d per hour.
scenarios: [paper_lobby]
seeds: {start: 0, count: 20}
modes: [fast]
experiment:
  baselines: false
  sample_videos: 0
grid:
  reward.action_values.explain_service: [-1.5, -5.0]
  experiment.after_policy: [softmax, greedy]
