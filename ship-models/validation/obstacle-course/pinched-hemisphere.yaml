# Pinched hemisphere with an 18° hole (MacNeal & Harder 1985; Belytschko et al. 1985), linear
# static. R = 10 m, h = 0.04 m (R/h = 250), E = 6.825e7 Pa, ν = 0.3; four radial point loads
# of 2 N on the equator, alternately inward and outward, 90° apart; the edge of the hole and
# the equator free. Quarter model (azimuth 0…90°): symmetry on the planes x = 0 and y = 0,
# half of each load on the quarter, uz held at one load point (the rigid translation along z).
# Reference: the radial deflection under the loads, 0.093 m (docs/validation.md).
title: Pinched hemisphere, 18 degree hole (shell obstacle course), linear static
materials:
  shell: {E: 6.825e7, nu: 0.3, density: 1}
geometry:
  - {type: hemisphere, name: hs, radius: 10, hole_angle_deg: 18, sector_deg: 90,
     thickness: 0.04, material: shell}
resolution: {spacing: 0.65}   # about 24 spacings along the quarter equator
boundary_conditions:
  - {type: symmetry, normal: [0, 1, 0], set: hs.side0}   # plane y = 0
  - {type: symmetry, normal: [1, 0, 0], set: hs.side1}   # plane x = 0
  - {type: fix, dofs: [uz], nearest: [10, 0, 0]}
loads:
  - {type: point_force, position: [10, 0, 0], force: [1, 0, 0], curve: constant}
  - {type: point_force, position: [0, 10, 0], force: [0, -1, 0], curve: constant}
output:
  gauges:
    - {name: load_x, position: [10, 0, 0]}
    - {name: load_y, position: [0, 10, 0]}
solver: {analysis: linear_static, end_time: 1.0}
