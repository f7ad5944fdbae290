# Tuning suite drive-suite: generate_suite(seed=0) of
# gamellm.design.tuning.suite wrote it; do not edit it by hand. Regenerate with
#   python -m gamellm.design.tuning.suite \
#     > src/gamellm/design/tuning/suites/drive-suite.yaml
format: gamellm.suite/1
name: drive-suite
seed: 0
heldout_from: 200000
scenarios:
- id: overtake_left-1
  template: overtake_left
  seed: 1
  part: tuning
  scenario:
    name: overtake_left-1
    description: Tuning suite, template overtake_left, seed 1.
    goal: Green (0.88 m/s) drives 0.54 m behind Red (0.47 m/s) in the centre lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the left lane, on the left, and
      stays there. Blue (0.23 m/s), well behind, keeps the centre lane and its speed.
    expect:
    - overtake: {who: Green, whom: Red, side: left}
    - stays_in_lane: {who: Red, lane: centre}
    - stays_in_lane: {who: Blue, lane: centre}
    - keeps_speed: {who: Blue}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.54, 0.0, 0.0, 0.47]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.0, 0.0, 0.88]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.93, 0.0, 0.0, 0.23]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.47, ahead_of: []}
    Green: {lane: left, speed: 0.88, ahead_of: [Red]}
    Blue: {lane: centre, speed: 0.23, ahead_of: []}
  params:
    Red: {target_speed: 0.47, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.88, target_lane: left, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.23, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: overtake_left-2
  template: overtake_left
  seed: 2
  part: tuning
  scenario:
    name: overtake_left-2
    description: Tuning suite, template overtake_left, seed 2.
    goal: Green (1 m/s) drives 0.65 m behind Red (0.68 m/s) in the right lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the left lane, on the left, and
      stays there.
    expect:
    - overtake: {who: Green, whom: Red, side: left}
    - stays_in_lane: {who: Red, lane: right}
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
      x0: [0.65, -0.1, 0.0, 0.68]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 1.0]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.68, ahead_of: []}
    Green: {lane: left, speed: 1.0, ahead_of: [Red]}
  params:
    Red: {target_speed: 0.68, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 1.0, target_lane: left, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
- id: overtake_right-101
  template: overtake_right
  seed: 101
  part: tuning
  scenario:
    name: overtake_right-101
    description: Tuning suite, template overtake_right, seed 101.
    goal: Green (0.96 m/s) drives 0.61 m behind Red (0.59 m/s) in the left lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the right lane, on the right, and
      stays there.
    expect:
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Red, lane: left}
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
      x0: [0.61, 0.1, 0.0, 0.59]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.96]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.59, ahead_of: []}
    Green: {lane: right, speed: 0.96, ahead_of: [Red]}
  params:
    Red: {target_speed: 0.59, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.96, target_lane: right, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
- id: overtake_right-102
  template: overtake_right
  seed: 102
  part: tuning
  scenario:
    name: overtake_right-102
    description: Tuning suite, template overtake_right, seed 102.
    goal: Green (0.97 m/s) drives 0.61 m behind Red (0.65 m/s) in the left lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the right lane, on the right, and
      stays there. Blue (0.49 m/s), well behind, keeps the left lane and its speed.
    expect:
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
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
      x0: [0.61, 0.1, 0.0, 0.65]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.97]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.92, 0.1, 0.0, 0.49]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.65, ahead_of: []}
    Green: {lane: right, speed: 0.97, ahead_of: [Red]}
    Blue: {lane: left, speed: 0.49, ahead_of: []}
  params:
    Red: {target_speed: 0.65, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.97, target_lane: right, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.49, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: no_overtake-201
  template: no_overtake
  seed: 201
  part: tuning
  scenario:
    name: no_overtake-201
    description: Tuning suite, template no_overtake, seed 201.
    goal: 'Green (0.97 m/s) drives in the right lane, 0.38 m behind Red (0.67 m/s), which drives in the
      left lane. Passing on the right is not allowed: Green slows down, stays in the right lane and stays
      behind Red; Red keeps its lane.'
    expect:
    - no_overtake: {who: Green, whom: Red}
    - behind_at_end: {who: Green, of: Red}
    - slows_down: {who: Green}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: right}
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
      x0: [0.38, 0.1, 0.0, 0.67]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.97]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.67, ahead_of: [Green]}
    Green: {lane: right, speed: 0.62, ahead_of: []}
  params:
    Red: {target_speed: 0.67, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.62, target_lane: right, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
- id: no_overtake-202
  template: no_overtake
  seed: 202
  part: tuning
  scenario:
    name: no_overtake-202
    description: Tuning suite, template no_overtake, seed 202.
    goal: 'Green (0.86 m/s) drives in the right lane, 0.39 m behind Red (0.59 m/s), which drives in the
      centre lane. Passing on the right is not allowed: Green slows down, stays in the right lane and
      stays behind Red; Red keeps its lane.'
    expect:
    - no_overtake: {who: Green, whom: Red}
    - behind_at_end: {who: Green, of: Red}
    - slows_down: {who: Green}
    - stays_in_lane: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: right}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.39, 0.0, 0.0, 0.59]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.2, 0.0, 0.86]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.59, ahead_of: [Green]}
    Green: {lane: right, speed: 0.54, ahead_of: []}
  params:
    Red: {target_speed: 0.59, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.54, target_lane: right, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
- id: yield-301
  template: yield
  seed: 301
  part: tuning
  scenario:
    name: yield-301
    description: Tuning suite, template yield, seed 301.
    goal: 'Green (1.01 m/s) drives 0.79 m behind Red (0.64 m/s) in the left lane. Red yields to the faster
      car: it moves over to the right lane. Green keeps to the left lane and overtakes Red on the left.
      Blue (0.48 m/s), well behind, keeps the left lane and its speed.'
    expect:
    - lane_at_end: {who: Red, lane: right}
    - stays_in_lane: {who: Green, lane: left}
    - overtake: {who: Green, whom: Red, side: left}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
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
      x0: [0.79, 0.1, 0.0, 0.64]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 1.01]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.96, 0.1, 0.0, 0.48]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.64, ahead_of: []}
    Green: {lane: left, speed: 1.01, ahead_of: [Red]}
    Blue: {lane: left, speed: 0.48, ahead_of: []}
  params:
    Red: {target_speed: 0.64, target_lane: right, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 1.01, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.48, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: yield-302
  template: yield
  seed: 302
  part: tuning
  scenario:
    name: yield-302
    description: Tuning suite, template yield, seed 302.
    goal: 'Green (0.95 m/s) drives 0.87 m behind Red (0.63 m/s) in the left lane. Red yields to the faster
      car: it moves over to the right lane. Green keeps to the left lane and overtakes Red on the left.
      Blue (0.4 m/s), well behind, keeps the left lane and its speed. Orange (0.4 m/s), well behind, keeps
      the right lane and its speed.'
    expect:
    - lane_at_end: {who: Red, lane: right}
    - stays_in_lane: {who: Green, lane: left}
    - overtake: {who: Green, whom: Red, side: left}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: right}
    - keeps_speed: {who: Orange}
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
      x0: [0.87, 0.1, 0.0, 0.63]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.95]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.99, 0.1, 0.0, 0.4]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.62, -0.1, 0.0, 0.4]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.63, ahead_of: []}
    Green: {lane: left, speed: 0.95, ahead_of: [Red]}
    Blue: {lane: left, speed: 0.4, ahead_of: []}
    Orange: {lane: right, speed: 0.4, ahead_of: []}
  params:
    Red: {target_speed: 0.63, target_lane: right, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.95, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.4, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.4, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: merge-401
  template: merge
  seed: 401
  part: tuning
  scenario:
    name: merge-401
    description: Tuning suite, template merge, seed 401.
    goal: Red (0.55 m/s) drives in the left lane; Green (0.84 m/s) drives nearly alongside it in the right
      lane. The right lane is closing, so Green merges into the left lane in front of Red and ends there.
      Red stays in the left lane. Blue (0.34 m/s), well behind, keeps the right lane and its speed.
    expect:
    - lane_at_end: {who: Green, lane: left}
    - ahead_at_end: {who: Green, of: Red}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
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
      x0: [0.06, 0.1, 0.0, 0.55]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.84]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.19, -0.1, 0.0, 0.34]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.55, ahead_of: []}
    Green: {lane: left, speed: 0.84, ahead_of: [Red]}
    Blue: {lane: right, speed: 0.34, ahead_of: []}
  params:
    Red: {target_speed: 0.55, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.84, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.34, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: merge-402
  template: merge
  seed: 402
  part: tuning
  scenario:
    name: merge-402
    description: Tuning suite, template merge, seed 402.
    goal: Red (0.54 m/s) drives in the right lane; Green (0.83 m/s) drives nearly alongside it in the
      left lane. The left lane is closing, so Green merges into the right lane in front of Red and ends
      there. Red stays in the right lane. Blue (0.3 m/s), well behind, keeps the left lane and its speed.
      Orange (0.38 m/s), well behind, keeps the right lane and its speed.
    expect:
    - lane_at_end: {who: Green, lane: right}
    - ahead_at_end: {who: Green, of: Red}
    - stays_in_lane: {who: Red, lane: right}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: right}
    - keeps_speed: {who: Orange}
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
      x0: [0.05, -0.1, 0.0, 0.54]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.83]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.92, 0.1, 0.0, 0.3]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.48, -0.1, 0.0, 0.38]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.54, ahead_of: []}
    Green: {lane: right, speed: 0.83, ahead_of: [Red]}
    Blue: {lane: left, speed: 0.3, ahead_of: []}
    Orange: {lane: right, speed: 0.38, ahead_of: []}
  params:
    Red: {target_speed: 0.54, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.83, target_lane: right, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.3, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.38, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: lane_change-501
  template: lane_change
  seed: 501
  part: tuning
  scenario:
    name: lane_change-501
    description: Tuning suite, template lane_change, seed 501.
    goal: Red (0.65 m/s) changes from the left lane to the right lane and ends there. Green (0.65 m/s),
      0.83 m behind it, keeps the left lane and its speed.
    expect:
    - lane_at_end: {who: Red, lane: right}
    - stays_in_lane: {who: Green, lane: left}
    - keeps_speed: {who: Green}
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
      x0: [0.83, 0.1, 0.0, 0.65]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.65]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.65, ahead_of: []}
    Green: {lane: left, speed: 0.65, ahead_of: []}
  params:
    Red: {target_speed: 0.65, target_lane: right, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.65, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: lane_change-502
  template: lane_change
  seed: 502
  part: tuning
  scenario:
    name: lane_change-502
    description: Tuning suite, template lane_change, seed 502.
    goal: Red (0.78 m/s) changes from the right lane to the centre lane and ends there. Green (0.62 m/s),
      0.77 m behind it, keeps the left lane and its speed.
    expect:
    - lane_at_end: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: left}
    - keeps_speed: {who: Green}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.77, -0.2, 0.0, 0.78]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.2, 0.0, 0.62]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.78, ahead_of: []}
    Green: {lane: left, speed: 0.62, ahead_of: []}
  params:
    Red: {target_speed: 0.78, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.62, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: keep_gap-601
  template: keep_gap
  seed: 601
  part: tuning
  scenario:
    name: keep_gap-601
    description: Tuning suite, template keep_gap, seed 601.
    goal: 'Green (0.92 m/s) drives 0.4 m behind Red (0.82 m/s) in the left lane. Red slows down to 0.5
      m/s; Green keeps its gap: it slows down to the same speed and stays behind Red in the left lane.'
    expect:
    - slows_down: {who: Red, by: 0.15}
    - slows_down: {who: Green, by: 0.15}
    - behind_at_end: {who: Green, of: Red}
    - no_overtake: {who: Green, whom: Red}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: left}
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
      x0: [0.4, 0.1, 0.0, 0.82]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.92]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.5, ahead_of: [Green]}
    Green: {lane: left, speed: 0.5, ahead_of: []}
  params:
    Red: {target_speed: 0.5, target_lane: left, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.5, target_lane: left, w_speed: 5.0, w_lane: 100.0, w_heading: 0.5}
- id: keep_gap-602
  template: keep_gap
  seed: 602
  part: tuning
  scenario:
    name: keep_gap-602
    description: Tuning suite, template keep_gap, seed 602.
    goal: 'Green (0.85 m/s) drives 0.48 m behind Red (0.76 m/s) in the centre lane. Red slows down to
      0.5 m/s; Green keeps its gap: it slows down to the same speed and stays behind Red in the centre
      lane.'
    expect:
    - slows_down: {who: Red, by: 0.15}
    - slows_down: {who: Green, by: 0.15}
    - behind_at_end: {who: Green, of: Red}
    - no_overtake: {who: Green, whom: Red}
    - stays_in_lane: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: centre}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.48, 0.0, 0.0, 0.76]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.0, 0.0, 0.85]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.5, ahead_of: [Green]}
    Green: {lane: centre, speed: 0.5, ahead_of: []}
  params:
    Red: {target_speed: 0.5, target_lane: centre, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.5, target_lane: centre, w_speed: 5.0, w_lane: 100.0, w_heading: 0.5}
- id: platoon-701
  template: platoon
  seed: 701
  part: tuning
  scenario:
    name: platoon-701
    description: Tuning suite, template platoon, seed 701.
    goal: '3 cars form a platoon in the left lane, in this order from the front: Red, Green, Blue. The
      leader Red keeps its speed (0.7 m/s) and its lane; the others move into the left lane behind it,
      in that order, and match its speed.'
    expect:
    - keeps_speed: {who: Red}
    - stays_in_lane: {who: Red, lane: left}
    - lane_at_end: {who: Green, lane: left}
    - behind_at_end: {who: Green, of: Red}
    - lane_at_end: {who: Blue, lane: left}
    - behind_at_end: {who: Blue, of: Green}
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
      x0: [0.0, 0.1, 0.0, 0.7]
      radius: 0.08
    - name: Green
      color: green
      x0: [-0.49, -0.1, 0.0, 0.69]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.09, -0.1, 0.0, 0.67]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.7, ahead_of: [Green]}
    Green: {lane: left, speed: 0.7, ahead_of: [Blue]}
    Blue: {lane: left, speed: 0.7, ahead_of: []}
  params:
    Red: {target_speed: 0.7, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.7, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.7, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
- id: platoon-702
  template: platoon
  seed: 702
  part: tuning
  scenario:
    name: platoon-702
    description: Tuning suite, template platoon, seed 702.
    goal: '4 cars form a platoon in the right lane, in this order from the front: Red, Green, Blue, Orange.
      The leader Red keeps its speed (0.65 m/s) and its lane; the others move into the right lane behind
      it, in that order, and match its speed.'
    expect:
    - keeps_speed: {who: Red}
    - stays_in_lane: {who: Red, lane: right}
    - lane_at_end: {who: Green, lane: right}
    - behind_at_end: {who: Green, of: Red}
    - lane_at_end: {who: Blue, lane: right}
    - behind_at_end: {who: Blue, of: Green}
    - lane_at_end: {who: Orange, lane: right}
    - behind_at_end: {who: Orange, of: Blue}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.0, -0.2, 0.0, 0.65]
      radius: 0.08
    - name: Green
      color: green
      x0: [-0.57, 0.2, 0.0, 0.6]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.05, 0.0, 0.0, 0.61]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.52, 0.2, 0.0, 0.65]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.65, ahead_of: [Green]}
    Green: {lane: right, speed: 0.65, ahead_of: [Blue]}
    Blue: {lane: right, speed: 0.65, ahead_of: [Orange]}
    Orange: {lane: right, speed: 0.65, ahead_of: []}
  params:
    Red: {target_speed: 0.65, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.65, target_lane: right, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.65, target_lane: right, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Orange: {target_speed: 0.65, target_lane: right, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
- id: overtake_left-200000
  template: overtake_left
  seed: 200000
  part: heldout
  scenario:
    name: overtake_left-200000
    description: Tuning suite, template overtake_left, seed 200000.
    goal: Green (0.92 m/s) drives 0.56 m behind Red (0.57 m/s) in the right lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the left lane, on the left, and
      stays there. Blue (0.34 m/s), well behind, keeps the right lane and its speed.
    expect:
    - overtake: {who: Green, whom: Red, side: left}
    - stays_in_lane: {who: Red, lane: right}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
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
      x0: [0.56, -0.1, 0.0, 0.57]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.92]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.9, -0.1, 0.0, 0.34]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.57, ahead_of: []}
    Green: {lane: left, speed: 0.92, ahead_of: [Red]}
    Blue: {lane: right, speed: 0.34, ahead_of: []}
  params:
    Red: {target_speed: 0.57, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.92, target_lane: left, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.34, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: overtake_left-200001
  template: overtake_left
  seed: 200001
  part: heldout
  scenario:
    name: overtake_left-200001
    description: Tuning suite, template overtake_left, seed 200001.
    goal: Green (1.04 m/s) drives 0.54 m behind Red (0.65 m/s) in the right lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the centre lane, on the left, and
      stays there.
    expect:
    - overtake: {who: Green, whom: Red, side: left}
    - stays_in_lane: {who: Red, lane: right}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.54, -0.2, 0.0, 0.65]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.2, 0.0, 1.04]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.65, ahead_of: []}
    Green: {lane: centre, speed: 1.04, ahead_of: [Red]}
  params:
    Red: {target_speed: 0.65, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 1.04, target_lane: centre, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
- id: overtake_left-200002
  template: overtake_left
  seed: 200002
  part: heldout
  scenario:
    name: overtake_left-200002
    description: Tuning suite, template overtake_left, seed 200002.
    goal: Green (0.86 m/s) drives 0.45 m behind Red (0.49 m/s) in the right lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the left lane, on the left, and
      stays there. Blue (0.25 m/s), well behind, keeps the right lane and its speed. Orange (0.31 m/s),
      well behind, keeps the left lane and its speed.
    expect:
    - overtake: {who: Green, whom: Red, side: left}
    - stays_in_lane: {who: Red, lane: right}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: left}
    - keeps_speed: {who: Orange}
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
      x0: [0.45, -0.1, 0.0, 0.49]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.86]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.09, -0.1, 0.0, 0.25]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.41, 0.1, 0.0, 0.31]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.49, ahead_of: []}
    Green: {lane: left, speed: 0.86, ahead_of: [Red]}
    Blue: {lane: right, speed: 0.25, ahead_of: []}
    Orange: {lane: left, speed: 0.31, ahead_of: []}
  params:
    Red: {target_speed: 0.49, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.86, target_lane: left, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.25, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.31, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: overtake_left-200003
  template: overtake_left
  seed: 200003
  part: heldout
  scenario:
    name: overtake_left-200003
    description: Tuning suite, template overtake_left, seed 200003.
    goal: Green (0.85 m/s) drives 0.59 m behind Red (0.52 m/s) in the right lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the left lane, on the left, and
      stays there.
    expect:
    - overtake: {who: Green, whom: Red, side: left}
    - stays_in_lane: {who: Red, lane: right}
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
      x0: [0.59, -0.1, 0.0, 0.52]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.85]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.52, ahead_of: []}
    Green: {lane: left, speed: 0.85, ahead_of: [Red]}
  params:
    Red: {target_speed: 0.52, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.85, target_lane: left, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
- id: overtake_left-200004
  template: overtake_left
  seed: 200004
  part: heldout
  scenario:
    name: overtake_left-200004
    description: Tuning suite, template overtake_left, seed 200004.
    goal: Green (0.9 m/s) drives 0.55 m behind Red (0.55 m/s) in the centre lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the left lane, on the left, and
      stays there.
    expect:
    - overtake: {who: Green, whom: Red, side: left}
    - stays_in_lane: {who: Red, lane: centre}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.55, 0.0, 0.0, 0.55]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.0, 0.0, 0.9]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.55, ahead_of: []}
    Green: {lane: left, speed: 0.9, ahead_of: [Red]}
  params:
    Red: {target_speed: 0.55, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.9, target_lane: left, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
- id: overtake_right-200100
  template: overtake_right
  seed: 200100
  part: heldout
  scenario:
    name: overtake_right-200100
    description: Tuning suite, template overtake_right, seed 200100.
    goal: Green (0.97 m/s) drives 0.47 m behind Red (0.56 m/s) in the left lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the right lane, on the right, and
      stays there. Blue (0.39 m/s), well behind, keeps the right lane and its speed.
    expect:
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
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
      x0: [0.47, 0.1, 0.0, 0.56]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.97]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.11, -0.1, 0.0, 0.39]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.56, ahead_of: []}
    Green: {lane: right, speed: 0.97, ahead_of: [Red]}
    Blue: {lane: right, speed: 0.39, ahead_of: []}
  params:
    Red: {target_speed: 0.56, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.97, target_lane: right, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.39, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: overtake_right-200101
  template: overtake_right
  seed: 200101
  part: heldout
  scenario:
    name: overtake_right-200101
    description: Tuning suite, template overtake_right, seed 200101.
    goal: Green (1.01 m/s) drives 0.67 m behind Red (0.58 m/s) in the left lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the right lane, on the right, and
      stays there. Blue (0.4 m/s), well behind, keeps the left lane and its speed. Orange (0.39 m/s),
      well behind, keeps the left lane and its speed.
    expect:
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: left}
    - keeps_speed: {who: Orange}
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
      x0: [0.67, 0.1, 0.0, 0.58]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 1.01]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.13, 0.1, 0.0, 0.4]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.45, 0.1, 0.0, 0.39]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.58, ahead_of: []}
    Green: {lane: right, speed: 1.01, ahead_of: [Red]}
    Blue: {lane: left, speed: 0.4, ahead_of: []}
    Orange: {lane: left, speed: 0.39, ahead_of: []}
  params:
    Red: {target_speed: 0.58, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 1.01, target_lane: right, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.4, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.39, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: overtake_right-200102
  template: overtake_right
  seed: 200102
  part: heldout
  scenario:
    name: overtake_right-200102
    description: Tuning suite, template overtake_right, seed 200102.
    goal: Green (1.02 m/s) drives 0.67 m behind Red (0.66 m/s) in the centre lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the right lane, on the right, and
      stays there.
    expect:
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Red, lane: centre}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.67, 0.0, 0.0, 0.66]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.0, 0.0, 1.02]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.66, ahead_of: []}
    Green: {lane: right, speed: 1.02, ahead_of: [Red]}
  params:
    Red: {target_speed: 0.66, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 1.02, target_lane: right, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
- id: overtake_right-200103
  template: overtake_right
  seed: 200103
  part: heldout
  scenario:
    name: overtake_right-200103
    description: Tuning suite, template overtake_right, seed 200103.
    goal: Green (0.97 m/s) drives 0.59 m behind Red (0.53 m/s) in the left lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the centre lane, on the right,
      and stays there.
    expect:
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Red, lane: left}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.59, 0.2, 0.0, 0.53]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.2, 0.0, 0.97]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.53, ahead_of: []}
    Green: {lane: centre, speed: 0.97, ahead_of: [Red]}
  params:
    Red: {target_speed: 0.53, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.97, target_lane: centre, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
- id: overtake_right-200104
  template: overtake_right
  seed: 200104
  part: heldout
  scenario:
    name: overtake_right-200104
    description: Tuning suite, template overtake_right, seed 200104.
    goal: Green (0.78 m/s) drives 0.52 m behind Red (0.46 m/s) in the left lane. Both want to keep their
      speed; Red is reluctant to switch lanes. Green overtakes Red via the right lane, on the right, and
      stays there. Blue (0.31 m/s), well behind, keeps the left lane and its speed. Orange (0.3 m/s),
      well behind, keeps the left lane and its speed.
    expect:
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: left}
    - keeps_speed: {who: Orange}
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
      x0: [0.52, 0.1, 0.0, 0.46]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.78]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.1, 0.1, 0.0, 0.31]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.47, 0.1, 0.0, 0.3]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.46, ahead_of: []}
    Green: {lane: right, speed: 0.78, ahead_of: [Red]}
    Blue: {lane: left, speed: 0.31, ahead_of: []}
    Orange: {lane: left, speed: 0.3, ahead_of: []}
  params:
    Red: {target_speed: 0.46, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.78, target_lane: right, w_speed: 5.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.31, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.3, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: no_overtake-200200
  template: no_overtake
  seed: 200200
  part: heldout
  scenario:
    name: no_overtake-200200
    description: Tuning suite, template no_overtake, seed 200200.
    goal: 'Green (0.77 m/s) drives in the right lane, 0.45 m behind Red (0.52 m/s), which drives in the
      left lane. Passing on the right is not allowed: Green slows down, stays in the right lane and stays
      behind Red; Red keeps its lane.'
    expect:
    - no_overtake: {who: Green, whom: Red}
    - behind_at_end: {who: Green, of: Red}
    - slows_down: {who: Green}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: right}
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
      x0: [0.45, 0.1, 0.0, 0.52]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.77]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.52, ahead_of: [Green]}
    Green: {lane: right, speed: 0.47, ahead_of: []}
  params:
    Red: {target_speed: 0.52, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.47, target_lane: right, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
- id: no_overtake-200201
  template: no_overtake
  seed: 200201
  part: heldout
  scenario:
    name: no_overtake-200201
    description: Tuning suite, template no_overtake, seed 200201.
    goal: 'Green (0.87 m/s) drives in the right lane, 0.39 m behind Red (0.62 m/s), which drives in the
      left lane. Passing on the right is not allowed: Green slows down, stays in the right lane and stays
      behind Red; Red keeps its lane.'
    expect:
    - no_overtake: {who: Green, whom: Red}
    - behind_at_end: {who: Green, of: Red}
    - slows_down: {who: Green}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: right}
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
      x0: [0.39, 0.1, 0.0, 0.62]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.87]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.62, ahead_of: [Green]}
    Green: {lane: right, speed: 0.57, ahead_of: []}
  params:
    Red: {target_speed: 0.62, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.57, target_lane: right, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
- id: no_overtake-200202
  template: no_overtake
  seed: 200202
  part: heldout
  scenario:
    name: no_overtake-200202
    description: Tuning suite, template no_overtake, seed 200202.
    goal: 'Green (0.75 m/s) drives in the right lane, 0.36 m behind Red (0.46 m/s), which drives in the
      centre lane. Passing on the right is not allowed: Green slows down, stays in the right lane and
      stays behind Red; Red keeps its lane. Blue (0.28 m/s), well behind, keeps the left lane and its
      speed.'
    expect:
    - no_overtake: {who: Green, whom: Red}
    - behind_at_end: {who: Green, of: Red}
    - slows_down: {who: Green}
    - stays_in_lane: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: right}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.36, 0.0, 0.0, 0.46]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.2, 0.0, 0.75]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.07, 0.2, 0.0, 0.28]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.46, ahead_of: [Green]}
    Green: {lane: right, speed: 0.41, ahead_of: []}
    Blue: {lane: left, speed: 0.28, ahead_of: []}
  params:
    Red: {target_speed: 0.46, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.41, target_lane: right, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.28, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: no_overtake-200203
  template: no_overtake
  seed: 200203
  part: heldout
  scenario:
    name: no_overtake-200203
    description: Tuning suite, template no_overtake, seed 200203.
    goal: 'Green (0.78 m/s) drives in the right lane, 0.43 m behind Red (0.48 m/s), which drives in the
      left lane. Passing on the right is not allowed: Green slows down, stays in the right lane and stays
      behind Red; Red keeps its lane. Blue (0.31 m/s), well behind, keeps the left lane and its speed.
      Orange (0.26 m/s), well behind, keeps the right lane and its speed.'
    expect:
    - no_overtake: {who: Green, whom: Red}
    - behind_at_end: {who: Green, of: Red}
    - slows_down: {who: Green}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: right}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: right}
    - keeps_speed: {who: Orange}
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
      x0: [0.43, 0.1, 0.0, 0.48]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.78]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.17, 0.1, 0.0, 0.31]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.43, -0.1, 0.0, 0.26]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.48, ahead_of: [Green]}
    Green: {lane: right, speed: 0.43, ahead_of: []}
    Blue: {lane: left, speed: 0.31, ahead_of: []}
    Orange: {lane: right, speed: 0.26, ahead_of: []}
  params:
    Red: {target_speed: 0.48, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.43, target_lane: right, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.31, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.26, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: no_overtake-200204
  template: no_overtake
  seed: 200204
  part: heldout
  scenario:
    name: no_overtake-200204
    description: Tuning suite, template no_overtake, seed 200204.
    goal: 'Green (0.77 m/s) drives in the right lane, 0.46 m behind Red (0.49 m/s), which drives in the
      centre lane. Passing on the right is not allowed: Green slows down, stays in the right lane and
      stays behind Red; Red keeps its lane.'
    expect:
    - no_overtake: {who: Green, whom: Red}
    - behind_at_end: {who: Green, of: Red}
    - slows_down: {who: Green}
    - stays_in_lane: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: right}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.46, 0.0, 0.0, 0.49]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.2, 0.0, 0.77]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.49, ahead_of: [Green]}
    Green: {lane: right, speed: 0.44, ahead_of: []}
  params:
    Red: {target_speed: 0.49, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.44, target_lane: right, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
- id: yield-200300
  template: yield
  seed: 200300
  part: heldout
  scenario:
    name: yield-200300
    description: Tuning suite, template yield, seed 200300.
    goal: 'Green (0.98 m/s) drives 0.76 m behind Red (0.58 m/s) in the right lane. Red yields to the faster
      car: it moves over to the left lane. Green keeps to the right lane and overtakes Red on the right.
      Blue (0.39 m/s), well behind, keeps the left lane and its speed. Orange (0.42 m/s), well behind,
      keeps the left lane and its speed.'
    expect:
    - lane_at_end: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: right}
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: left}
    - keeps_speed: {who: Orange}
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
      x0: [0.76, -0.1, 0.0, 0.58]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.98]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.97, 0.1, 0.0, 0.39]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.54, 0.1, 0.0, 0.42]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.58, ahead_of: []}
    Green: {lane: right, speed: 0.98, ahead_of: [Red]}
    Blue: {lane: left, speed: 0.39, ahead_of: []}
    Orange: {lane: left, speed: 0.42, ahead_of: []}
  params:
    Red: {target_speed: 0.58, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.98, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.39, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.42, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: yield-200301
  template: yield
  seed: 200301
  part: heldout
  scenario:
    name: yield-200301
    description: Tuning suite, template yield, seed 200301.
    goal: 'Green (0.94 m/s) drives 0.77 m behind Red (0.64 m/s) in the right lane. Red yields to the faster
      car: it moves over to the centre lane. Green keeps to the right lane and overtakes Red on the right.
      Blue (0.44 m/s), well behind, keeps the right lane and its speed.'
    expect:
    - lane_at_end: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: right}
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.77, -0.2, 0.0, 0.64]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.2, 0.0, 0.94]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.19, -0.2, 0.0, 0.44]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.64, ahead_of: []}
    Green: {lane: right, speed: 0.94, ahead_of: [Red]}
    Blue: {lane: right, speed: 0.44, ahead_of: []}
  params:
    Red: {target_speed: 0.64, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.94, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.44, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: yield-200302
  template: yield
  seed: 200302
  part: heldout
  scenario:
    name: yield-200302
    description: Tuning suite, template yield, seed 200302.
    goal: 'Green (1.07 m/s) drives 0.77 m behind Red (0.68 m/s) in the right lane. Red yields to the faster
      car: it moves over to the centre lane. Green keeps to the right lane and overtakes Red on the right.
      Blue (0.48 m/s), well behind, keeps the left lane and its speed.'
    expect:
    - lane_at_end: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: right}
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.77, -0.2, 0.0, 0.68]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.2, 0.0, 1.07]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.0, 0.2, 0.0, 0.48]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.68, ahead_of: []}
    Green: {lane: right, speed: 1.07, ahead_of: [Red]}
    Blue: {lane: left, speed: 0.48, ahead_of: []}
  params:
    Red: {target_speed: 0.68, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 1.07, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.48, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: yield-200303
  template: yield
  seed: 200303
  part: heldout
  scenario:
    name: yield-200303
    description: Tuning suite, template yield, seed 200303.
    goal: 'Green (0.91 m/s) drives 0.76 m behind Red (0.47 m/s) in the right lane. Red yields to the faster
      car: it moves over to the left lane. Green keeps to the right lane and overtakes Red on the right.
      Blue (0.29 m/s), well behind, keeps the left lane and its speed. Orange (0.27 m/s), well behind,
      keeps the right lane and its speed.'
    expect:
    - lane_at_end: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: right}
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: right}
    - keeps_speed: {who: Orange}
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
      x0: [0.76, -0.1, 0.0, 0.47]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.91]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.12, 0.1, 0.0, 0.29]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.6, -0.1, 0.0, 0.27]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.47, ahead_of: []}
    Green: {lane: right, speed: 0.91, ahead_of: [Red]}
    Blue: {lane: left, speed: 0.29, ahead_of: []}
    Orange: {lane: right, speed: 0.27, ahead_of: []}
  params:
    Red: {target_speed: 0.47, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.91, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.29, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.27, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: yield-200304
  template: yield
  seed: 200304
  part: heldout
  scenario:
    name: yield-200304
    description: Tuning suite, template yield, seed 200304.
    goal: 'Green (0.94 m/s) drives 0.86 m behind Red (0.56 m/s) in the right lane. Red yields to the faster
      car: it moves over to the centre lane. Green keeps to the right lane and overtakes Red on the right.
      Blue (0.32 m/s), well behind, keeps the centre lane and its speed.'
    expect:
    - lane_at_end: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: right}
    - overtake: {who: Green, whom: Red, side: right}
    - stays_in_lane: {who: Blue, lane: centre}
    - keeps_speed: {who: Blue}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.86, -0.2, 0.0, 0.56]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.2, 0.0, 0.94]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.12, 0.0, 0.0, 0.32]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.56, ahead_of: []}
    Green: {lane: right, speed: 0.94, ahead_of: [Red]}
    Blue: {lane: centre, speed: 0.32, ahead_of: []}
  params:
    Red: {target_speed: 0.56, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.94, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.32, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: merge-200400
  template: merge
  seed: 200400
  part: heldout
  scenario:
    name: merge-200400
    description: Tuning suite, template merge, seed 200400.
    goal: Red (0.62 m/s) drives in the centre lane; Green (0.91 m/s) drives nearly alongside it in the
      right lane. The right lane is closing, so Green merges into the centre lane in front of Red and
      ends there. Red stays in the centre lane.
    expect:
    - lane_at_end: {who: Green, lane: centre}
    - ahead_at_end: {who: Green, of: Red}
    - stays_in_lane: {who: Red, lane: centre}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.01, 0.0, 0.0, 0.62]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.2, 0.0, 0.91]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.62, ahead_of: []}
    Green: {lane: centre, speed: 0.91, ahead_of: [Red]}
  params:
    Red: {target_speed: 0.62, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.91, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
- id: merge-200401
  template: merge
  seed: 200401
  part: heldout
  scenario:
    name: merge-200401
    description: Tuning suite, template merge, seed 200401.
    goal: Red (0.51 m/s) drives in the left lane; Green (0.8 m/s) drives nearly alongside it in the centre
      lane. The centre lane is closing, so Green merges into the left lane in front of Red and ends there.
      Red stays in the left lane. Blue (0.32 m/s), well behind, keeps the right lane and its speed. Orange
      (0.27 m/s), well behind, keeps the centre lane and its speed.
    expect:
    - lane_at_end: {who: Green, lane: left}
    - ahead_at_end: {who: Green, of: Red}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: centre}
    - keeps_speed: {who: Orange}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.04, 0.2, 0.0, 0.51]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.0, 0.0, 0.8]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.99, -0.2, 0.0, 0.32]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.54, 0.0, 0.0, 0.27]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.51, ahead_of: []}
    Green: {lane: left, speed: 0.8, ahead_of: [Red]}
    Blue: {lane: right, speed: 0.32, ahead_of: []}
    Orange: {lane: centre, speed: 0.27, ahead_of: []}
  params:
    Red: {target_speed: 0.51, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.8, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.32, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.27, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: merge-200402
  template: merge
  seed: 200402
  part: heldout
  scenario:
    name: merge-200402
    description: Tuning suite, template merge, seed 200402.
    goal: Red (0.6 m/s) drives in the left lane; Green (0.82 m/s) drives nearly alongside it in the right
      lane. The right lane is closing, so Green merges into the left lane in front of Red and ends there.
      Red stays in the left lane. Blue (0.38 m/s), well behind, keeps the right lane and its speed. Orange
      (0.38 m/s), well behind, keeps the left lane and its speed.
    expect:
    - lane_at_end: {who: Green, lane: left}
    - ahead_at_end: {who: Green, of: Red}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: left}
    - keeps_speed: {who: Orange}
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
      x0: [0.04, 0.1, 0.0, 0.6]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.82]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.01, -0.1, 0.0, 0.38]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.6, 0.1, 0.0, 0.38]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.6, ahead_of: []}
    Green: {lane: left, speed: 0.82, ahead_of: [Red]}
    Blue: {lane: right, speed: 0.38, ahead_of: []}
    Orange: {lane: left, speed: 0.38, ahead_of: []}
  params:
    Red: {target_speed: 0.6, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.82, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.38, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.38, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: merge-200403
  template: merge
  seed: 200403
  part: heldout
  scenario:
    name: merge-200403
    description: Tuning suite, template merge, seed 200403.
    goal: Red (0.61 m/s) drives in the centre lane; Green (0.87 m/s) drives nearly alongside it in the
      left lane. The left lane is closing, so Green merges into the centre lane in front of Red and ends
      there. Red stays in the centre lane.
    expect:
    - lane_at_end: {who: Green, lane: centre}
    - ahead_at_end: {who: Green, of: Red}
    - stays_in_lane: {who: Red, lane: centre}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.03, 0.0, 0.0, 0.61]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.2, 0.0, 0.87]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.61, ahead_of: []}
    Green: {lane: centre, speed: 0.87, ahead_of: [Red]}
  params:
    Red: {target_speed: 0.61, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.87, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
- id: merge-200404
  template: merge
  seed: 200404
  part: heldout
  scenario:
    name: merge-200404
    description: Tuning suite, template merge, seed 200404.
    goal: Red (0.63 m/s) drives in the right lane; Green (0.86 m/s) drives nearly alongside it in the
      left lane. The left lane is closing, so Green merges into the right lane in front of Red and ends
      there. Red stays in the right lane.
    expect:
    - lane_at_end: {who: Green, lane: right}
    - ahead_at_end: {who: Green, of: Red}
    - stays_in_lane: {who: Red, lane: right}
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
      x0: [0.05, -0.1, 0.0, 0.63]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.86]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.63, ahead_of: []}
    Green: {lane: right, speed: 0.86, ahead_of: [Red]}
  params:
    Red: {target_speed: 0.63, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.86, target_lane: right, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
- id: lane_change-200500
  template: lane_change
  seed: 200500
  part: heldout
  scenario:
    name: lane_change-200500
    description: Tuning suite, template lane_change, seed 200500.
    goal: Red (0.65 m/s) changes from the right lane to the left lane and ends there. Green (0.65 m/s),
      0.74 m behind it, keeps the right lane and its speed.
    expect:
    - lane_at_end: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: right}
    - keeps_speed: {who: Green}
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
      x0: [0.74, -0.1, 0.0, 0.65]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.65]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.65, ahead_of: []}
    Green: {lane: right, speed: 0.65, ahead_of: []}
  params:
    Red: {target_speed: 0.65, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.65, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: lane_change-200501
  template: lane_change
  seed: 200501
  part: heldout
  scenario:
    name: lane_change-200501
    description: Tuning suite, template lane_change, seed 200501.
    goal: Red (0.55 m/s) changes from the right lane to the centre lane and ends there. Green (0.75 m/s),
      0.8 m behind it, keeps the left lane and its speed.
    expect:
    - lane_at_end: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: left}
    - keeps_speed: {who: Green}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.8, -0.2, 0.0, 0.55]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.2, 0.0, 0.75]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.55, ahead_of: []}
    Green: {lane: left, speed: 0.75, ahead_of: []}
  params:
    Red: {target_speed: 0.55, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.75, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: lane_change-200502
  template: lane_change
  seed: 200502
  part: heldout
  scenario:
    name: lane_change-200502
    description: Tuning suite, template lane_change, seed 200502.
    goal: Red (0.71 m/s) changes from the right lane to the left lane and ends there. Green (0.71 m/s),
      0.91 m behind it, keeps the right lane and its speed. Blue (0.56 m/s), well behind, keeps the left
      lane and its speed.
    expect:
    - lane_at_end: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: right}
    - keeps_speed: {who: Green}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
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
      x0: [0.91, -0.1, 0.0, 0.71]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.71]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.97, 0.1, 0.0, 0.56]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.71, ahead_of: []}
    Green: {lane: right, speed: 0.71, ahead_of: []}
    Blue: {lane: left, speed: 0.56, ahead_of: []}
  params:
    Red: {target_speed: 0.71, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.71, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.56, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: lane_change-200503
  template: lane_change
  seed: 200503
  part: heldout
  scenario:
    name: lane_change-200503
    description: Tuning suite, template lane_change, seed 200503.
    goal: Red (0.85 m/s) changes from the right lane to the centre lane and ends there. Green (0.76 m/s),
      0.69 m behind it, keeps the left lane and its speed.
    expect:
    - lane_at_end: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: left}
    - keeps_speed: {who: Green}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.69, -0.2, 0.0, 0.85]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.2, 0.0, 0.76]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.85, ahead_of: []}
    Green: {lane: left, speed: 0.76, ahead_of: []}
  params:
    Red: {target_speed: 0.85, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.76, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: lane_change-200504
  template: lane_change
  seed: 200504
  part: heldout
  scenario:
    name: lane_change-200504
    description: Tuning suite, template lane_change, seed 200504.
    goal: Red (0.52 m/s) changes from the left lane to the right lane and ends there. Green (0.52 m/s),
      0.68 m behind it, keeps the left lane and its speed. Blue (0.36 m/s), well behind, keeps the right
      lane and its speed.
    expect:
    - lane_at_end: {who: Red, lane: right}
    - stays_in_lane: {who: Green, lane: left}
    - keeps_speed: {who: Green}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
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
      x0: [0.68, 0.1, 0.0, 0.52]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.52]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.91, -0.1, 0.0, 0.36]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.52, ahead_of: []}
    Green: {lane: left, speed: 0.52, ahead_of: []}
    Blue: {lane: right, speed: 0.36, ahead_of: []}
  params:
    Red: {target_speed: 0.52, target_lane: right, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Green: {target_speed: 0.52, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Blue: {target_speed: 0.36, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: keep_gap-200600
  template: keep_gap
  seed: 200600
  part: heldout
  scenario:
    name: keep_gap-200600
    description: Tuning suite, template keep_gap, seed 200600.
    goal: 'Green (0.91 m/s) drives 0.54 m behind Red (0.84 m/s) in the centre lane. Red slows down to
      0.54 m/s; Green keeps its gap: it slows down to the same speed and stays behind Red in the centre
      lane. Blue (0.69 m/s), well behind, keeps the right lane and its speed.'
    expect:
    - slows_down: {who: Red, by: 0.15}
    - slows_down: {who: Green, by: 0.15}
    - behind_at_end: {who: Green, of: Red}
    - no_overtake: {who: Green, whom: Red}
    - stays_in_lane: {who: Red, lane: centre}
    - stays_in_lane: {who: Green, lane: centre}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.54, 0.0, 0.0, 0.84]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.0, 0.0, 0.91]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.99, -0.2, 0.0, 0.69]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.54, ahead_of: [Green]}
    Green: {lane: centre, speed: 0.54, ahead_of: []}
    Blue: {lane: right, speed: 0.69, ahead_of: []}
  params:
    Red: {target_speed: 0.54, target_lane: centre, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.54, target_lane: centre, w_speed: 5.0, w_lane: 100.0, w_heading: 0.5}
    Blue: {target_speed: 0.69, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: keep_gap-200601
  template: keep_gap
  seed: 200601
  part: heldout
  scenario:
    name: keep_gap-200601
    description: Tuning suite, template keep_gap, seed 200601.
    goal: 'Green (0.9 m/s) drives 0.49 m behind Red (0.82 m/s) in the right lane. Red slows down to 0.5
      m/s; Green keeps its gap: it slows down to the same speed and stays behind Red in the right lane.
      Blue (0.63 m/s), well behind, keeps the right lane and its speed. Orange (0.6 m/s), well behind,
      keeps the right lane and its speed.'
    expect:
    - slows_down: {who: Red, by: 0.15}
    - slows_down: {who: Green, by: 0.15}
    - behind_at_end: {who: Green, of: Red}
    - no_overtake: {who: Green, whom: Red}
    - stays_in_lane: {who: Red, lane: right}
    - stays_in_lane: {who: Green, lane: right}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: right}
    - keeps_speed: {who: Orange}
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
      x0: [0.49, -0.1, 0.0, 0.82]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.9]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.99, -0.1, 0.0, 0.63]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.62, -0.1, 0.0, 0.6]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.5, ahead_of: [Green]}
    Green: {lane: right, speed: 0.5, ahead_of: []}
    Blue: {lane: right, speed: 0.63, ahead_of: []}
    Orange: {lane: right, speed: 0.6, ahead_of: []}
  params:
    Red: {target_speed: 0.5, target_lane: right, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.5, target_lane: right, w_speed: 5.0, w_lane: 100.0, w_heading: 0.5}
    Blue: {target_speed: 0.63, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.6, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: keep_gap-200602
  template: keep_gap
  seed: 200602
  part: heldout
  scenario:
    name: keep_gap-200602
    description: Tuning suite, template keep_gap, seed 200602.
    goal: 'Green (0.79 m/s) drives 0.56 m behind Red (0.74 m/s) in the right lane. Red slows down to 0.49
      m/s; Green keeps its gap: it slows down to the same speed and stays behind Red in the right lane.
      Blue (0.51 m/s), well behind, keeps the left lane and its speed.'
    expect:
    - slows_down: {who: Red, by: 0.15}
    - slows_down: {who: Green, by: 0.15}
    - behind_at_end: {who: Green, of: Red}
    - no_overtake: {who: Green, whom: Red}
    - stays_in_lane: {who: Red, lane: right}
    - stays_in_lane: {who: Green, lane: right}
    - stays_in_lane: {who: Blue, lane: left}
    - keeps_speed: {who: Blue}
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
      x0: [0.56, -0.1, 0.0, 0.74]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, -0.1, 0.0, 0.79]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.06, 0.1, 0.0, 0.51]
      radius: 0.08
  truth:
    Red: {lane: right, speed: 0.49, ahead_of: [Green]}
    Green: {lane: right, speed: 0.49, ahead_of: []}
    Blue: {lane: left, speed: 0.51, ahead_of: []}
  params:
    Red: {target_speed: 0.49, target_lane: right, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.49, target_lane: right, w_speed: 5.0, w_lane: 100.0, w_heading: 0.5}
    Blue: {target_speed: 0.51, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: keep_gap-200603
  template: keep_gap
  seed: 200603
  part: heldout
  scenario:
    name: keep_gap-200603
    description: Tuning suite, template keep_gap, seed 200603.
    goal: 'Green (0.64 m/s) drives 0.53 m behind Red (0.6 m/s) in the left lane. Red slows down to 0.31
      m/s; Green keeps its gap: it slows down to the same speed and stays behind Red in the left lane.'
    expect:
    - slows_down: {who: Red, by: 0.15}
    - slows_down: {who: Green, by: 0.15}
    - behind_at_end: {who: Green, of: Red}
    - no_overtake: {who: Green, whom: Red}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: left}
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
      x0: [0.53, 0.1, 0.0, 0.6]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.64]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.31, ahead_of: [Green]}
    Green: {lane: left, speed: 0.31, ahead_of: []}
  params:
    Red: {target_speed: 0.31, target_lane: left, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.31, target_lane: left, w_speed: 5.0, w_lane: 100.0, w_heading: 0.5}
- id: keep_gap-200604
  template: keep_gap
  seed: 200604
  part: heldout
  scenario:
    name: keep_gap-200604
    description: Tuning suite, template keep_gap, seed 200604.
    goal: 'Green (0.88 m/s) drives 0.52 m behind Red (0.8 m/s) in the left lane. Red slows down to 0.52
      m/s; Green keeps its gap: it slows down to the same speed and stays behind Red in the left lane.
      Blue (0.62 m/s), well behind, keeps the right lane and its speed. Orange (0.6 m/s), well behind,
      keeps the right lane and its speed.'
    expect:
    - slows_down: {who: Red, by: 0.15}
    - slows_down: {who: Green, by: 0.15}
    - behind_at_end: {who: Green, of: Red}
    - no_overtake: {who: Green, whom: Red}
    - stays_in_lane: {who: Red, lane: left}
    - stays_in_lane: {who: Green, lane: left}
    - stays_in_lane: {who: Blue, lane: right}
    - keeps_speed: {who: Blue}
    - stays_in_lane: {who: Orange, lane: right}
    - keeps_speed: {who: Orange}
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
      x0: [0.52, 0.1, 0.0, 0.8]
      radius: 0.08
    - name: Green
      color: green
      x0: [0.0, 0.1, 0.0, 0.88]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.92, -0.1, 0.0, 0.62]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.45, -0.1, 0.0, 0.6]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.52, ahead_of: [Green]}
    Green: {lane: left, speed: 0.52, ahead_of: []}
    Blue: {lane: right, speed: 0.62, ahead_of: []}
    Orange: {lane: right, speed: 0.6, ahead_of: []}
  params:
    Red: {target_speed: 0.52, target_lane: left, w_speed: 5.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.52, target_lane: left, w_speed: 5.0, w_lane: 100.0, w_heading: 0.5}
    Blue: {target_speed: 0.62, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Orange: {target_speed: 0.6, target_lane: right, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
- id: platoon-200700
  template: platoon
  seed: 200700
  part: heldout
  scenario:
    name: platoon-200700
    description: Tuning suite, template platoon, seed 200700.
    goal: '3 cars form a platoon in the centre lane, in this order from the front: Red, Green, Blue. The
      leader Red keeps its speed (0.76 m/s) and its lane; the others move into the centre lane behind
      it, in that order, and match its speed.'
    expect:
    - keeps_speed: {who: Red}
    - stays_in_lane: {who: Red, lane: centre}
    - lane_at_end: {who: Green, lane: centre}
    - behind_at_end: {who: Green, of: Red}
    - lane_at_end: {who: Blue, lane: centre}
    - behind_at_end: {who: Blue, of: Green}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.0, 0.0, 0.0, 0.76]
      radius: 0.08
    - name: Green
      color: green
      x0: [-0.49, -0.2, 0.0, 0.74]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.06, -0.2, 0.0, 0.73]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.76, ahead_of: [Green]}
    Green: {lane: centre, speed: 0.76, ahead_of: [Blue]}
    Blue: {lane: centre, speed: 0.76, ahead_of: []}
  params:
    Red: {target_speed: 0.76, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.76, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.76, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
- id: platoon-200701
  template: platoon
  seed: 200701
  part: heldout
  scenario:
    name: platoon-200701
    description: Tuning suite, template platoon, seed 200701.
    goal: '4 cars form a platoon in the centre lane, in this order from the front: Red, Green, Blue, Orange.
      The leader Red keeps its speed (0.66 m/s) and its lane; the others move into the centre lane behind
      it, in that order, and match its speed.'
    expect:
    - keeps_speed: {who: Red}
    - stays_in_lane: {who: Red, lane: centre}
    - lane_at_end: {who: Green, lane: centre}
    - behind_at_end: {who: Green, of: Red}
    - lane_at_end: {who: Blue, lane: centre}
    - behind_at_end: {who: Blue, of: Green}
    - lane_at_end: {who: Orange, lane: centre}
    - behind_at_end: {who: Orange, of: Blue}
    dt: 0.1
    horizon: 50
    road:
      lanes: {left: 0.2, centre: 0.0, right: -0.2}
      walls: [-0.3, 0.3]
      speed_limits: [0.0, 1.5]
    control_bounds:
      steer: [-2.0, 2.0]
      accel: [-2.5, 2.5]
    players:
    - name: Red
      color: red
      x0: [0.0, 0.0, 0.0, 0.66]
      radius: 0.08
    - name: Green
      color: green
      x0: [-0.52, 0.2, 0.0, 0.62]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.99, -0.2, 0.0, 0.64]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.56, -0.2, 0.0, 0.63]
      radius: 0.08
  truth:
    Red: {lane: centre, speed: 0.66, ahead_of: [Green]}
    Green: {lane: centre, speed: 0.66, ahead_of: [Blue]}
    Blue: {lane: centre, speed: 0.66, ahead_of: [Orange]}
    Orange: {lane: centre, speed: 0.66, ahead_of: []}
  params:
    Red: {target_speed: 0.66, target_lane: centre, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.66, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.66, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Orange: {target_speed: 0.66, target_lane: centre, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
- id: platoon-200702
  template: platoon
  seed: 200702
  part: heldout
  scenario:
    name: platoon-200702
    description: Tuning suite, template platoon, seed 200702.
    goal: '3 cars form a platoon in the left lane, in this order from the front: Red, Green, Blue. The
      leader Red keeps its speed (0.58 m/s) and its lane; the others move into the left lane behind it,
      in that order, and match its speed.'
    expect:
    - keeps_speed: {who: Red}
    - stays_in_lane: {who: Red, lane: left}
    - lane_at_end: {who: Green, lane: left}
    - behind_at_end: {who: Green, of: Red}
    - lane_at_end: {who: Blue, lane: left}
    - behind_at_end: {who: Blue, of: Green}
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
      x0: [0.0, 0.1, 0.0, 0.58]
      radius: 0.08
    - name: Green
      color: green
      x0: [-0.57, -0.1, 0.0, 0.55]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.14, -0.1, 0.0, 0.57]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.58, ahead_of: [Green]}
    Green: {lane: left, speed: 0.58, ahead_of: [Blue]}
    Blue: {lane: left, speed: 0.58, ahead_of: []}
  params:
    Red: {target_speed: 0.58, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.58, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.58, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
- id: platoon-200703
  template: platoon
  seed: 200703
  part: heldout
  scenario:
    name: platoon-200703
    description: Tuning suite, template platoon, seed 200703.
    goal: '3 cars form a platoon in the left lane, in this order from the front: Red, Green, Blue. The
      leader Red keeps its speed (0.75 m/s) and its lane; the others move into the left lane behind it,
      in that order, and match its speed.'
    expect:
    - keeps_speed: {who: Red}
    - stays_in_lane: {who: Red, lane: left}
    - lane_at_end: {who: Green, lane: left}
    - behind_at_end: {who: Green, of: Red}
    - lane_at_end: {who: Blue, lane: left}
    - behind_at_end: {who: Blue, of: Green}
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
      x0: [0.0, 0.1, 0.0, 0.75]
      radius: 0.08
    - name: Green
      color: green
      x0: [-0.46, -0.1, 0.0, 0.71]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-0.92, -0.1, 0.0, 0.75]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.75, ahead_of: [Green]}
    Green: {lane: left, speed: 0.75, ahead_of: [Blue]}
    Blue: {lane: left, speed: 0.75, ahead_of: []}
  params:
    Red: {target_speed: 0.75, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.75, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.75, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
- id: platoon-200704
  template: platoon
  seed: 200704
  part: heldout
  scenario:
    name: platoon-200704
    description: Tuning suite, template platoon, seed 200704.
    goal: '4 cars form a platoon in the left lane, in this order from the front: Red, Green, Blue, Orange.
      The leader Red keeps its speed (0.79 m/s) and its lane; the others move into the left lane behind
      it, in that order, and match its speed.'
    expect:
    - keeps_speed: {who: Red}
    - stays_in_lane: {who: Red, lane: left}
    - lane_at_end: {who: Green, lane: left}
    - behind_at_end: {who: Green, of: Red}
    - lane_at_end: {who: Blue, lane: left}
    - behind_at_end: {who: Blue, of: Green}
    - lane_at_end: {who: Orange, lane: left}
    - behind_at_end: {who: Orange, of: Blue}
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
      x0: [0.0, 0.1, 0.0, 0.79]
      radius: 0.08
    - name: Green
      color: green
      x0: [-0.48, -0.1, 0.0, 0.83]
      radius: 0.08
    - name: Blue
      color: blue
      x0: [-1.07, -0.1, 0.0, 0.76]
      radius: 0.08
    - name: Orange
      color: orange
      x0: [-1.62, -0.1, 0.0, 0.82]
      radius: 0.08
  truth:
    Red: {lane: left, speed: 0.79, ahead_of: [Green]}
    Green: {lane: left, speed: 0.79, ahead_of: [Blue]}
    Blue: {lane: left, speed: 0.79, ahead_of: [Orange]}
    Orange: {lane: left, speed: 0.79, ahead_of: []}
  params:
    Red: {target_speed: 0.79, target_lane: left, w_speed: 1.0, w_lane: 10.0, w_heading: 0.5}
    Green: {target_speed: 0.79, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Blue: {target_speed: 0.79, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
    Orange: {target_speed: 0.79, target_lane: left, w_speed: 1.0, w_lane: 1.0, w_heading: 0.5}
