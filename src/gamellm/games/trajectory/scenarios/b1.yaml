# Benchmark B1: replica of ALGAMES's 2-player straight road with road edges and an obstacle.
# Q = 0.1·diag(0, 10, 1, 1) -> w_lane 1, w_heading 0.1, w_speed 0.1; R = 0.1·I; Qf = 10·Q.
# Goal y of player 2 is -0.05, given here as the lane "lower".
name: b1
description: ALGAMES straight-road replica, 2 unicycles, N = 41, dt = 0.075, one obstacle.
dt: 0.075
horizon: 41
road:
  lanes: {upper: 0.10, lower: -0.05}
  walls: [-0.185, 0.185]            # road width 0.37
  speed_limits: [0.0, 2.0]
control_bounds:
  steer: [-3.0, 3.0]
  accel: [-3.0, 3.0]
obstacles:
  - {x: 0.50, y: -0.17, radius: 0.06}
players:
  - name: P1
    color: tab:blue
    x0: [-1.0, 0.10, 0.0, 0.60]
    radius: 0.08
    params: {target_speed: 0.60, target_lane: upper, w_lane: 1.0, w_heading: 0.1, w_speed: 0.1,
             w_steer: 0.1, w_accel: 0.1, w_terminal: 10.0}
  - name: P2
    color: tab:orange
    x0: [-1.0, -0.10, 0.0, 0.60]
    radius: 0.08
    params: {target_speed: 0.80, target_lane: lower, w_lane: 1.0, w_heading: 0.1, w_speed: 0.1,
             w_steer: 0.1, w_accel: 0.1, w_terminal: 10.0}
