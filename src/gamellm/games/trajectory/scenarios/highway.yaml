# The paper's highway (§4.1, benchmark B2): a straight two-lane road, cars drive towards +x,
# "left" is +y. Both cars start in the left lane; Green (0.9 m/s) is 0.5 m behind Red (0.6 m/s).
name: highway
description: >
  Two-lane highway of paper §4.1: Green (0.9 m/s) is 0.5 m behind Red (0.6 m/s),
  both in the left lane.
dt: 0.1
horizon: 20            # knot points (states x_0 .. x_19)
road:
  lanes: {left: 0.1, right: -0.1}   # lane name -> centre y
  walls: [-0.2, 0.2]                # y of the two road edges
  speed_limits: [0.0, 1.5]
control_bounds:                     # bounded by default: no "passing through" between knots
  steer: [-2.0, 2.0]                # rad/s
  accel: [-2.5, 2.5]                # m/s²
players:
  - name: Red
    color: red
    x0: [0.5, 0.1, 0.0, 0.6]        # px, py, heading, speed
    radius: 0.08
    params: {target_speed: 0.6, target_lane: left, w_lane: 1.0}
  - name: Green
    color: green
    x0: [0.0, 0.1, 0.0, 0.9]
    radius: 0.08
    params: {target_speed: 0.9, target_lane: left, w_lane: 1.0}
