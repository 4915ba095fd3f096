# Peng et al. (2019), Section 4.5: side-protection cabin under a near-field blast (Zhu et al. 2004).
# The drawing was lost; every dimension below is chosen and documented in docs/ship-models.md.
# Broadside shell in the plane y = 0 (x ∈ [0, 1.4], z ∈ [0, 1.5]); the cabin extends inboard
# (y < 0): defensive longitudinal bulkhead at y = -0.15, water-resistant longitudinal bulkhead
# at y = -0.43 (0.28 m apart), main deck at z = 1.5, bottom at z = 0, end bulkheads at x = 0 and
# 1.4, two 60 mm flat-bar stiffeners along x on each longitudinal plate. Plating 9.30 m² in all.
# Spacing variants: cabin-20mm.yaml, cabin-15mm.yaml, cabin-10mm.yaml, cabin-8mm.yaml (this file
# is the 20 mm one).
title: Side-protection cabin under a 20 g TNT blast (seed 4.5), 20 mm
geometry:
  - type: cabin
    name: cabin
    length: 1.4
    breadth: 0.43
    height: 1.5
    origin: [0, 0, 0]
    defensive_bulkhead_offset: 0.15
    watertight_bulkhead_offset: 0.43
    stiffener_count: 2           # per longitudinal plate, at z = 0.5 and 1.0 m
    web_height: 0.06
    profile: flat
    thickness: 0.006
    material: {default: normal_steel, defensive_bulkhead: low_alloy_steel, deck: low_alloy_steel}
resolution:
  spacing: 0.02
boundary_conditions:
  - {type: clamped, components: [cabin.watertight_bulkhead]}
loads:
  - {type: cabin_blast, charge_position: [0.7, 0.25, 0.75], charge_mass: 0.02,
     components: [cabin.shell]}
output:
  interval: 1e-4
  history_interval: 1e-6
  gauges:
    - {name: max_load_point, position: [0.7, 0.0, 0.75]}
solver: {analysis: dynamic, end_time: 5e-3}
