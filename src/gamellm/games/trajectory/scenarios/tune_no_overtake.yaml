# Cost-tuning scenario of paper §4.1.1 (no overtake): the highway of §4.1 with a horizon long
# enough for the manoeuvre (5 s). The players carry no cost parameters: the tuner designs them.
name: tune_no_overtake
description: >
  Paper §4.1.1: overtaking only from the left, so Green must slow down behind Red.
goal: >
  Two cars drive in the left lane of a two-lane highway. Overtaking is only allowed from the
  left. Green (0.9 m/s) is 0.5 m behind Red (0.6 m/s). Both cars wish to maintain their driving
  speed. Red is reluctant to switch lanes. Green is forced to slow down to avoid crashing into
  Red, and does not overtake it.
expect:
  no_overtake: {who: Green, whom: Red}
  slows_down: {who: Green}
  stays_in_lane: {who: Red, lane: left}
dt: 0.1
horizon: 50
road:
  lanes: {left: 0.1, right: -0.1}
  walls: [-0.2, 0.2]
  speed_limits: [0.0, 1.5]
control_bounds:
  steer: [-2.0, 2.0]
  accel: [-2.5, 2.5]
players:
  - name: Red
    color: red
    x0: [0.5, 0.1, 0.0, 0.6]
    radius: 0.08
  - name: Green
    color: green
    x0: [0.0, 0.1, 0.0, 0.9]
    radius: 0.08
