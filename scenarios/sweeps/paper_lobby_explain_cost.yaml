# The accuracy / service-use trade-off on the paper's protocol: how dear should explaining the
# service (a8) be? The learned Q_A's false calls are mostly a8 to people who hesitate or
# approach and then do not use the tablet: a cheap a8 pays whenever a few of them do. Ten
# seeds per cost, the full protocol (3 learning days, Before 13.7 h, After 26.7 h). Run with
#   ucql sweep scenarios/sweeps/paper_lobby_explain_cost.yaml --workers 2
name: paper_lobby_explain_cost
description: >-
  V_a of explaining the service (a8) from the previous default -1.5 to -5 (the default now),
  seeds 0-9, full protocol, softmax After test:
  After accuracy against service users and discomfort per hour.
scenarios: [paper_lobby]
seeds: {start: 0, count: 10}
modes: [fast]
experiment:
  baselines: false
  sample_videos: 0
  after_policy: softmax   # as when docs/reward_design.md's table was measured (now greedy)
grid:
  reward.action_values.explain_service: [-1.5, -3.0, -4.0, -5.0]
