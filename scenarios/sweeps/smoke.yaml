# The smallest sweep worth running: two seeds x two call costs on a very short protocol.
# Seconds, not minutes: for trying the machinery (local vs ray, resume) on a laptop.
name: smoke
scenarios: [paper_lobby]
seeds: [0, 1]
experiment:
  learn_days: 0.25
  hours_per_day: 2.0
  before_hours: 1.0
  after_hours: 1.0
  baselines: false
  sample_videos: 0
grid:
  reward.action_values.greet: [-0.3, -1.0]
