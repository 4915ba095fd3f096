# Simply supported square plate under uniform pressure, linear static: the thin limit of the
# obstacle course (shear locking). a = 1 m, h = 1 mm (h/a = 1e-3), steel, q = 1 Pa, the hard
# (Kirchhoff-like) simple support on all four edges. Reference: Timoshenko & Woinowsky-Krieger
# (1959), Table 8: w_centre = 0.00406235 q a⁴ / D, D = E h³ / (12 (1 − ν²)) (the shear term of
# a Mindlin plate adds 0.0005 % at this h/a; docs/validation.md).
title: Thin simply supported plate (h/a = 1e-3), linear static
materials:
  steel: {E: 210e9, nu: 0.3, density: 7850}
geometry:
  - {type: plate, name: plate, size: [1, 1], origin: [0, 0, 0], thickness: 0.001, material: steel}
resolution: {spacing: 0.0625}   # 16 spacings across
boundary_conditions:
  - {type: simply_supported, edge_direction: [0, 1, 0], box: [-0.001, -0.001, -1, 0.001, 1.001, 1]}
  - {type: simply_supported, edge_direction: [0, 1, 0], box: [0.999, -0.001, -1, 1.001, 1.001, 1]}
  - {type: simply_supported, edge_direction: [1, 0, 0], box: [-0.001, -0.001, -1, 1.001, 0.001, 1]}
  - {type: simply_supported, edge_direction: [1, 0, 0], box: [-0.001, 0.999, -1, 1.001, 1.001, 1]}
loads:
  - {type: pressure, magnitude: 1.0, curve: constant, follower: false}
output:
  gauges:
    - {name: centre, position: [0.5, 0.5, 0]}
solver: {analysis: linear_static, end_time: 1.0}
