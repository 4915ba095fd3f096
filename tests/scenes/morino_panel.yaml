# Seed §4.2: 120° cylindrical panel (Morino, Leech, Witmer 1971) under a normal velocity impulse.
# The axis runs along x through the origin; the crown points along +z.
title: Morino cylindrical panel under velocity impulse (seed 4.2)
geometry:
  - type: cylindrical_panel
    name: panel
    radius: 0.074613        # mid-surface radius [m]
    length: 0.31902         # [m]
    angle_deg: 120
    origin: [0, 0, 0]
    axis: [1, 0, 0]
    crown: [0, 0, 1]
    thickness: 3.175e-3
    material: aluminium_6061_t6
resolution: {spacing: 8e-3}
boundary_conditions:
  - {type: simply_supported, components: [panel], box: [-0.001, -1, -1, 0.001, 1, 1]}
  - {type: simply_supported, components: [panel], box: [0.31802, -1, -1, 0.32002, 1, 1]}
  - {type: clamped, set: panel.edges, box: [0.001, -1, -1, 0.31802, 1, 1]}
initial_conditions:
  # Central patch: axial middle 0.2592 m, ±30° of arc about the crown (z >= R cos 30°).
  - {type: velocity, normal_speed: -143.51, box: [0.02991, -1, 0.0646, 0.28911, 1, 1]}
output:
  gauges: [{name: gauge, position: [0.167, 0.0, 0.074613]}]
solver: {end_time: 1e-3, thickness_points: 5}
