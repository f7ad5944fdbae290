# A scenario of your own (the "write a scenario file" guide): three lanes, a slow car in the
# middle one and a faster car behind it that should pass on the left. Cars drive towards +x and
# "left" is +y.
name: three_lanes
description: >
  Three-lane road: Blue (1.0 m/s) is 0.6 m behind slow Red (0.5 m/s) in the middle lane.
goal: >
  Red keeps to the middle lane at its speed. Blue overtakes Red on the left and ends ahead of
  it.
expect:
  overtake: {who: Blue, whom: Red, side: left}
  stays_in_lane: {who: Red, lane: middle}
dt: 0.1
horizon: 40
road:
  lanes: {left: 0.2, middle: 0.0, right: -0.2}
  walls: [-0.3, 0.3]
  speed_limits: [0.0, 1.5]
control_bounds:
  steer: [-2.0, 2.0]
  accel: [-2.5, 2.5]
players:
  - name: Red
    color: red
    x0: [0.6, 0.0, 0.0, 0.5]
    radius: 0.08
    params: {target_speed: 0.5, target_lane: middle, w_lane: 5.0}
  - name: Blue
    color: blue
    x0: [0.0, 0.0, 0.0, 1.0]
    radius: 0.08
    params: {target_speed: 1.0, target_lane: left}
