# Generated: gamellm scenario highway --cars 8 --seed 0 (tests/games/trajectory check that it
# still equals the generator's output). The solver benchmark's highway8 (benchmarks/trajectory.py).
name: highway8
description: 8 cars on a three-lane highway (gamellm scenario highway --cars 8 --seed
  0); some overtakers must pass a slower car ahead.
dt: 0.1
horizon: 41
road:
  lanes: {left: 0.2, middle: 0.0, right: -0.2}
  walls: [-0.3, 0.3]
  speed_limits: [0.0, 1.5]
control_bounds:
  steer: [-2.0, 2.0]
  accel: [-2.5, 2.5]
players:
- name: Car1
  color: tab:blue
  x0: [0.032, 0.2, 0.0, 0.59]
  radius: 0.08
  params: {target_speed: 1.0, target_lane: left}
- name: Car2
  color: tab:red
  x0: [0.302, -0.2, 0.0, 0.55]
  radius: 0.08
  params: {target_speed: 0.55, target_lane: right}
- name: Car3
  color: tab:green
  x0: [0.641, 0.2, 0.0, 0.69]
  radius: 0.08
  params: {target_speed: 0.69, target_lane: left}
- name: Car4
  color: tab:orange
  x0: [0.93, -0.2, 0.0, 0.66]
  radius: 0.08
  params: {target_speed: 1.0, target_lane: middle}
- name: Car5
  color: tab:purple
  x0: [1.227, 0.2, 0.0, 0.69]
  radius: 0.08
  params: {target_speed: 1.0, target_lane: middle}
- name: Car6
  color: tab:brown
  x0: [1.541, -0.2, 0.0, 0.55]
  radius: 0.08
  params: {target_speed: 0.55, target_lane: right}
- name: Car7
  color: tab:blue
  x0: [1.843, 0.2, 0.0, 0.56]
  radius: 0.08
  params: {target_speed: 0.56, target_lane: left}
- name: Car8
  color: tab:red
  x0: [2.136, -0.2, 0.0, 0.58]
  radius: 0.08
  params: {target_speed: 0.58, target_lane: right}
