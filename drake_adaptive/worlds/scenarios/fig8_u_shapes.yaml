# Wai & Liu, Fig. 8: "U-shape obstacles placed in the workspace".
name: fig8_u_shapes
description: >-
  Rebuilt layout: the figure is lost. From section IV: object (3, 5.5) and
  the initial postures (3, 1) and (2.5, 2.5) are the paper's. The prose has
  the robot from (3, 1) meet an obstacle "at the direct front" (point a),
  turn right in obstacle avoidance and leave for the object at b; from
  (2.5, 2.5) it starts in obstacle avoidance (so an obstacle is within sonar
  range of that start) and leaves at c. Rebuilt as a U opening towards the
  starts (a trap for a purely reactive robot) with (2.5, 2.5) inside its
  mouth, and a second, smaller U opening upwards near the object. Initial
  headings are not given: each start faces the object.
goal: [3.0, 5.5]
starts:
  - [3.0, 1.0, 1.5708]
  - [2.5, 2.5, 1.4056]
obstacles:
  # U opening down: bar 1.9..4.1 at v 3.3..3.5, arms down to v = 2.1.
  - !Box {center: [3.0, 3.4], size: [2.2, 0.2]}
  - !Box {center: [2.0, 2.8], size: [0.2, 1.2]}
  - !Box {center: [4.0, 2.8], size: [0.2, 1.2]}
  # Smaller U opening up, to the left below the object.
  - !Box {center: [1.4, 4.3], size: [1.0, 0.2]}
  - !Box {center: [1.0, 4.65], size: [0.2, 0.5]}
  - !Box {center: [1.8, 4.65], size: [0.2, 0.5]}
workspace: [0.0, 0.0, 6.0, 6.0]
t_max: 1500.0
