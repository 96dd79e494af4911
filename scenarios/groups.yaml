# The paper's named limitation: passersby walking together. Pairs and triples share an
# intention and a pace; companions glance at each other (less attention left for the robot);
# a call heard by one is heard by all; when one member comes over or leaves, each companion
# follows with probability behaviour.engagement.group_follow. The robot still addresses one
# person (the estimator's target), so the others are bystanders of every call.
extends: paper_lobby
name: groups
description: >-
  The paper's company entrance with visitors in pairs and triples: who to address, and whether
  a call that wins one member wins (or startles) the group.

crowd:
  flows:
    - name: to_wc
      route: seats_to_wc
      rate_per_hour: 1.1
      group_size: {1: 0.4, 2: 0.45, 3: 0.15}
      then:
        - route: wc_to_seats
          wait_s: {mean: 180.0, sd: 60.0, low: 60.0, high: 480.0}
          away: true
    - name: to_exhibit
      route: seats_to_exhibit
      rate_per_hour: 1.3
      group_size: {1: 0.3, 2: 0.5, 3: 0.2}
      then:
        - route: exhibit_to_seats
          wait_s: {mean: 30.0, sd: 15.0, low: 8.0, high: 90.0}
          away: false
    - name: arriving
      route: entrance_to_seats
      rate_per_hour: 0.7
      group_size: {1: 0.4, 2: 0.4, 3: 0.2}
    - name: leaving
      route: seats_to_entrance
      rate_per_hour: 0.7
      group_size: {1: 0.4, 2: 0.4, 3: 0.2}
