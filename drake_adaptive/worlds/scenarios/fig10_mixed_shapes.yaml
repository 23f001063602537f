# Wai & Liu, Fig. 10: "obstacles with different shape placed in the workspace".
name: fig10_mixed_shapes
description: >-
  Rebuilt layout: the figure is lost. From section IV: object (5, 5) and
  initial posture (0.5, 0.5) are the paper's; the paper says only that the
  robot "can successfully pass through obstacles with different shape".
  Rebuilt with two disks, a triangle, an L-shaped (concave) polygon, a
  pentagon and a turned rectangle, three of them near the straight line
  from the start to the object. The initial heading is not given: the
  start faces the object.
goal: [5.0, 5.0]
starts:
  - [0.5, 0.5, 0.7854]
obstacles:
  - !Circle {center: [1.4, 1.6], radius: 0.4}
  - !Polygon {vertices: [[2.5, 2.4], [3.5, 2.6], [2.8, 3.3]]}
  - !Polygon {vertices: [[3.7, 3.7], [4.5, 3.7], [4.5, 4.4], [4.3, 4.4], [4.3, 3.9], [3.7, 3.9]]}
  - !Polygon {vertices: [[1.2, 4.0], [1.8, 3.9], [2.0, 4.4], [1.6, 4.8], [1.1, 4.5]]}
  - !Box {center: [4.6, 1.8], size: [1.0, 0.5], angle: 0.5}
  - !Circle {center: [3.0, 5.0], radius: 0.3}
workspace: [0.0, 0.0, 6.0, 6.0]
t_max: 1500.0
