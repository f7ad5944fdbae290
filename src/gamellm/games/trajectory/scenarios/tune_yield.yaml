# Cost-tuning scenario (ours): yielding to a faster car. Red, slow, drives in the left lane with
# fast Green behind it; Red moves over to the right lane and Green passes on the left.
name: tune_yield
description: >
  Yield: slow Red moves to the right lane to let faster Green pass on the left.
goal: >
  Two cars drive in the left lane of a two-lane highway. Green (1.0 m/s) is 0.8 m behind Red
  (0.6 m/s). Red yields to the faster car: it moves over to the right lane. Green keeps to the
  left lane and overtakes Red on the left.
expect:
  lane_at_end: {who: Red, lane: right}
  stays_in_lane: {who: Green, lane: left}
  overtake: {who: Green, whom: Red, side: left}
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
    x0: [0.8, 0.1, 0.0, 0.6]
    radius: 0.08
  - name: Green
    color: green
    x0: [0.0, 0.1, 0.0, 1.0]
    radius: 0.08
