# Wai & Liu, Fig. 9: "cluttered maze placed in the workspace".
name: fig9_cluttered_maze
description: >-
  Rebuilt layout: the figure is lost. From section IV: object (5, 5) and
  initial posture (0.5, 1.5) are the paper's. The prose gives the order of
  modes along the path: obstacle avoidance from the start to a, a right turn
  in avoidance (r_s = 0) to b, motion tracking (r_s = 1) to c, avoidance to
  d, tracking with no obstacle around to e where an obstacle is met at the
  direct front, avoidance to f, tracking to the object. Three walls are
  placed one after another on the robot's way so that a run meets obstacles
  in that order, and five more walls and blocks stand off that way; they
  are not the paper's walls. The initial heading is not given: the start
  faces the object.
goal: [5.0, 5.0]
starts:
  - [0.5, 1.5, 0.6610]
obstacles:
  # On the way: met from the start (to a, b), at c (to d), at e (to f).
  - !Box {center: [1.2, 1.1], size: [0.2, 1.6]}
  - !Box {center: [2.3, 3.6], size: [1.8, 0.2]}
  - !Box {center: [4.5, 4.3], size: [1.4, 0.2]}
  # Clutter off the way.
  - !Box {center: [3.3, 1.2], size: [1.6, 0.2]}
  - !Box {center: [5.2, 1.8], size: [0.2, 1.6]}
  - !Box {center: [0.9, 4.9], size: [0.6, 0.6]}
  - !Box {center: [2.9, 5.3], size: [1.4, 0.2]}
  - !Circle {center: [4.3, 2.4], radius: 0.25}
workspace: [0.0, 0.0, 6.0, 6.0]
t_max: 1500.0
