# Benchmark B3: 3-player on-ramp merge, N = 41 knots, dt = 0.1 (4 s).
# Geometry (cars drive towards +x, left is +y):
#   main road: two lanes, centres y = 0.1 (left) and y = -0.1 (right), upper edge y = 0.2;
#   on-ramp / acceleration lane: centre y = -0.3 below the main road. Its lower edge is the
#   polyline below: y = -0.4 up to x = 0.6, rising linearly to y = -0.2 at x = 1.8 (the ramp
#   ends there), then the ordinary right edge y = -0.2. The edge constraint is the vertical
#   clearance py − y_edge(px) ≥ radius (slope 1/6, so within 1.4 % of the Euclidean distance).
# Players: Left cruises in the left lane (0.7 m/s); Right drives in the right lane (0.7 m/s) and
# Merge starts on the ramp 0.1 m ahead of Right but slower (0.6 m/s): Merge must enter the
# right lane before the ramp ends, right in front of Right, who has to give way (the left lane
# is taken by Left).
name: b3
description: 3-player on-ramp merge; the ramp lane ends between x = 0.6 and x = 1.8.
dt: 0.1
horizon: 41
road:
  lanes: {left: 0.1, right: -0.1, ramp: -0.3}
  walls: [-0.4, 0.2]
  lower_edge: [[0.6, -0.4], [1.8, -0.2]]
  speed_limits: [0.0, 1.5]
control_bounds:
  steer: [-2.0, 2.0]
  accel: [-2.5, 2.5]
players:
  - name: Left
    color: tab:blue
    x0: [0.1, 0.1, 0.0, 0.7]
    radius: 0.08
    params: {target_speed: 0.7, target_lane: left}
  - name: Right
    color: tab:red
    x0: [-0.05, -0.1, 0.0, 0.7]
    radius: 0.08
    params: {target_speed: 0.7, target_lane: right}
  - name: Merge
    color: tab:green
    x0: [0.05, -0.3, 0.0, 0.6]
    radius: 0.08
    params: {target_speed: 0.7, target_lane: right, w_lane: 2.0}
