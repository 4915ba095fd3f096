# Pinched cylinder with end diaphragms (Belytschko et al. 1985; MacNeal & Harder 1985),
# linear static. R = 300 m, length 600 m, h = 3 m, E = 3e6 Pa, ν = 0.3; two opposite radial
# point loads P = 1 N at mid-span, the ends on rigid diaphragms (the displacements in the end
# plane held). One eighth of the cylinder: x from the diaphragm (0) to mid-span (300), the arc
# from the loaded crown (+z) to +y, symmetry on the three cut planes, P/4 on the octant.
# Reference: the radial deflection under the load, 1.82488e-5 m (docs/validation.md).
title: Pinched cylinder with end diaphragms (shell obstacle course), linear static
materials:
  shell: {E: 3.0e6, nu: 0.3, density: 1}
geometry:
  - {type: cylindrical_panel, name: cyl, radius: 300, length: 300, angle_deg: 90,
     axis: [1, 0, 0], crown: [0, 1, 1], thickness: 3.0, material: shell}
resolution: {spacing: 14.7}   # 32 spacings along the quarter arc
boundary_conditions:
  - {type: fix, dofs: [uy, uz], set: cyl.end0}                               # diaphragm
  - {type: symmetry, normal: [1, 0, 0], set: cyl.end1}                       # mid-span
  - {type: symmetry, normal: [0, 1, 0], box: [-1, -0.01, -1, 301, 0.01, 301]} # plane y = 0
  - {type: symmetry, normal: [0, 0, 1], box: [-1, -1, -0.01, 301, 301, 0.01]} # plane z = 0
loads:
  - {type: point_force, position: [300, 0, 300], force: [0, 0, -0.25], curve: constant}
output:
  gauges:
    - {name: load_point, position: [300, 0, 300]}
solver: {analysis: linear_static, end_time: 1.0}
