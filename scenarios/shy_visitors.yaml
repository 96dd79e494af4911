# A lobby of easily startled people, where calling is usually wrong: more crossers, everyone
# more sensitive to sudden speech, comfort starting lower and interest shielding less. A
# greeting still wins the odd undecided visitor who is already looking, but a robot that calls
# whoever it sees discomforts far more people per crosser than in paper_lobby.
extends: paper_lobby
name: shy_visitors
description: >-
  The paper's company entrance with shy, easily startled visitors: a policy that calls freely
  pays in discomfort; waiting, gestures and well-timed words do better.

crowd:
  flows:
    - name: to_wc
      route: seats_to_wc
      rate_per_hour: 2.0
      then:
        - route: wc_to_seats
          wait_s: {mean: 180.0, sd: 60.0, low: 60.0, high: 480.0}
          away: true
    - name: to_exhibit
      route: seats_to_exhibit
      rate_per_hour: 1.2
      then:
        - route: exhibit_to_seats
          wait_s: {mean: 30.0, sd: 15.0, low: 8.0, high: 90.0}
          away: false
    - name: arriving
      route: entrance_to_seats
      rate_per_hour: 1.1
    - name: leaving
      route: seats_to_entrance
      rate_per_hour: 1.1

behaviour:
  population:
    to_wc: {crossing: 0.9, undecided: 0.1}
    to_exhibit: {curious: 0.5, undecided: 0.5}
  intentions:
    crossing:
      comfort: {mean: 0.72, sd: 0.08, low: 0.5, high: 0.95}
      sensitivity: {mean: 1.9, sd: 0.4, low: 0.8, high: 3.0}
    undecided:
      comfort: {mean: 0.75, sd: 0.08, low: 0.5, high: 0.95}
      sensitivity: {mean: 1.6, sd: 0.4, low: 0.6, high: 3.0}
    curious:
      comfort: {mean: 0.8, sd: 0.06, low: 0.6, high: 1.0}
      sensitivity: {mean: 1.3, sd: 0.3, low: 0.5, high: 2.5}
  dynamics:
    interest_shield: 0.5
