# Scordelis–Lo roof (Belytschko et al. 1985; MacNeal & Harder 1985), linear static.
# Cylindrical roof R = 25 m, length 50 m, 80° arc (±40° about the crown), h = 0.25 m,
# E = 4.32e8 Pa, ν = 0, self weight 90 N/m² (density 360 kg/m³ × 0.25 m × 1 m/s²). The ends
# stand on rigid diaphragms (the displacements in the end plane are held, the axial one is
# free); the straight sides are free. Half model: x from the diaphragm (0) to mid-span (25),
# symmetry at mid-span. Reference: the vertical deflection at the middle of a free edge,
# 0.3024 m (the deep-shell value of the obstacle course; docs/validation.md).
title: Scordelis-Lo roof (shell obstacle course), linear static
materials:
  roof: {E: 4.32e8, nu: 0.0, density: 360}
geometry:
  - {type: cylindrical_panel, name: roof, radius: 25, length: 25, angle_deg: 80,
     axis: [1, 0, 0], crown: [0, 0, 1], thickness: 0.25, material: roof}
resolution: {spacing: 1.09}   # 16 spacings along the free edge's 40° half arc
boundary_conditions:
  - {type: fix, dofs: [uy, uz], set: roof.end0}        # rigid diaphragm at x = 0
  - {type: symmetry, normal: [1, 0, 0], set: roof.end1} # mid-span
loads:
  - {type: gravity, acceleration: [0, 0, -1]}
output:
  gauges:
    - {name: free_edge_midspan, position: [25, 16.0697, 19.1511]}
solver: {analysis: linear_static, end_time: 1.0}
