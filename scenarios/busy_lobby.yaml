# The paper's lobby at a busy hour: several passersby in view at once, so the robot must pick
# whom to address (the estimator's priority rule: the most engaged person, nearest first), and
# every call is heard by everyone near enough, addressed or not. A test of target choice and of
# what calling costs when it startles bystanders.
extends: paper_lobby
name: busy_lobby
description: >-
  The paper's company entrance at a busy hour: four times the paper's traffic plus visitors
  walking straight from the entrance to the W.C. past the exhibit, so two to four people are
  often in the sensed area together.

routes:
  entrance_to_wc: [entrance_outside, entrance_inside, seats_corner, exhibit_cross, wc_approach, wc]

crowd:
  flows:
    - name: to_wc
      route: seats_to_wc
      rate_per_hour: 6.5
      then:
        - route: wc_to_seats
          wait_s: {mean: 180.0, sd: 60.0, low: 60.0, high: 480.0}
          away: true
    - name: to_exhibit
      route: seats_to_exhibit
      rate_per_hour: 7.0
      then:
        - route: exhibit_to_seats
          wait_s: {mean: 30.0, sd: 15.0, low: 8.0, high: 90.0}
          away: false
    - name: arriving
      route: entrance_to_seats
      rate_per_hour: 4.0
    - name: leaving
      route: seats_to_entrance
      rate_per_hour: 4.0
    - name: through                     # straight from the entrance to the W.C.
      route: entrance_to_wc
      rate_per_hour: 4.0
  max_people: 14

behaviour:
  population:
    through: {crossing: 0.7, hurried: 0.2, undecided: 0.1}
