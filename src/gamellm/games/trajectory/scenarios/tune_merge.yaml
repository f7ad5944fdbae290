# Cost-tuning scenario (ours): a merge. Blue drives in the right lane nearly alongside Red, which
# drives in the left lane more slowly; Blue must get into the left lane ahead of Red.
name: tune_merge
description: >
  Merge: Blue, nearly alongside Red in the right lane, moves into the left lane in front of Red.
goal: >
  Two cars drive nearly side by side on a two-lane highway: Red (0.6 m/s) in the left lane, Blue
  (0.8 m/s) in the right lane, 0.05 m behind Red. The right lane is closing, so Blue merges into
  the left lane in front of Red and ends there. Red stays in the left lane.
expect:
  lane_at_end: {who: Blue, lane: left}
  ahead_at_end: {who: Blue, of: Red}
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
    x0: [0.15, 0.1, 0.0, 0.6]
    radius: 0.08
  - name: Blue
    color: blue
    x0: [0.1, -0.1, 0.0, 0.8]
    radius: 0.08
