# Cost-tuning scenario of paper §4.1.2 (force overtake): same highway, Green must pass Red on
# the right (the paper's tuner needed four rounds of feedback).
name: tune_force_overtake
description: >
  Paper §4.1.2: Green overtakes Red via the right lane; Red keeps its lane.
goal: >
  Two cars drive in the left lane of a two-lane highway. Green (0.9 m/s) is 0.5 m behind Red
  (0.6 m/s). Both cars want to maintain their driving speed. Red is reluctant to switch lanes.
  Green overtakes Red via the right lane.
expect:
  overtake: {who: Green, whom: Red, side: right}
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
