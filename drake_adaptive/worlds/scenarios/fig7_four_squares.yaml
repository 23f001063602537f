# Wai & Liu, Fig. 7: "four square obstacles placed in the workspace".
name: fig7_four_squares
description: >-
  Rebuilt layout: the figure is lost. From section IV: object (3, 5.5) and
  the three initial postures (1.5, 1), (3, 1), (4, 2.8) are the paper's.
  The four 0.6 m squares are placed so that each start's straight line to
  the object meets at least one of them (the paper says only that the robot
  avoids the obstacles and reaches the object from every start), at least
  1.1 m apart so that each is met on its own. Initial headings are not
  given: each start faces the object.
goal: [3.0, 5.5]
starts:
  - [1.5, 1.0, 1.2490]
  - [3.0, 1.0, 1.5708]
  - [4.0, 2.8, 1.9255]
obstacles:
  - !Box {center: [3.0, 2.2], size: [0.6, 0.6]}
  - !Box {center: [1.8, 2.1], size: [0.6, 0.6]}
  - !Box {center: [3.65, 3.8], size: [0.6, 0.6]}
  - !Box {center: [2.2, 4.4], size: [0.6, 0.6]}
workspace: [0.0, 0.0, 6.0, 6.0]
t_max: 1500.0
