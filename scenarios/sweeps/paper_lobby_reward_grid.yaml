# Seeds x a reward grid on the paper's lobby: does a cheaper or dearer call, or a stronger
# discomfort penalty, change what UCQL learns? Run with
#   ucql sweep scenarios/sweeps/paper_lobby_reward_grid.yaml            (local process pool)
#   ucql sweep scenarios/sweeps/paper_lobby_reward_grid.yaml --backend ray
# Rerun the same command after a kill: finished tasks are skipped.
name: paper_lobby_reward_grid
description: >-
  Call cost (V_a of the calling actions) x the penalty for a passerby who turns away
  (V_s of *->leaving), five seeds each, on a shortened protocol (1 learning day, 9 h After).
scenarios: [paper_lobby]
seeds: {start: 0, count: 5}
modes: [fast]
experiment:
  learn_days: 1.0
  before_hours: 4.5
  after_hours: 9.0
  baselines: true
  sample_videos: 0
settings:
  - name: paper                      # the scenario's reward as it is
  - name: stern                      # every discomfort transition costs twice as much
    set:
      reward.discomfort:
        look_at->leaving: 6.0
        hesitating->leaving: 6.0
        approaching->leaving: 6.0
        look_at->passing_by: 2.0
        hesitating->passing_by: 2.0
        approaching->passing_by: 3.0
grid:
  reward.action_values.greet: [-0.1, -0.3, -1.0]
