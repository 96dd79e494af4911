# The defaults (V_a(a8) = -5, a greedy After test) were chosen on seeds 0-19; this checks them
# on twenty seeds no choice has seen, against the literal softmax After test and against the
# previous defaults (V_a(a8) = -1.5, softmax). Full protocol. Run with
#   ucql sweep scenarios/sweeps/paper_lobby_heldout.yaml --workers 2
name: paper_lobby_heldout
description: >-
  Seeds 20-39, full protocol: the defaults, the defaults with the After test at Q_A's learned
  softmax temperatures, and the previous defaults.
scenarios: [paper_lobby]
seeds: {start: 20, count: 20}
modes: [fast]
experiment:
  baselines: false
  sample_videos: 0
settings:
  - name: defaults
  - name: softmax After
    set:
      experiment.after_policy: softmax
  - name: previous defaults
    set:
      reward.action_values.explain_service: -1.5
      experiment.after_policy: softmax
