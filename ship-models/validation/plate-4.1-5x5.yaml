# Peng et al. (2019), Section 4.1: simply supported square plate under a step pressure,
# 5 x 5 particles. Elastic–perfectly plastic aluminium-like plate, a = 0.254 m,
# h = 6.35 mm, 2.07 MPa held from t = 0 (about 2.7x the collapse pressure, large deflection).
# Supports "ss-movable" as the FE reference: transverse displacement zero on the edges, in-plane
# motion free; the in-plane rigid-body modes are removed at the four mid-side particles by
# fixing the displacement normal to the symmetry line (consistent with symmetry).
# Reference: tests/validation/reference-data/plate-step-pressure/ (FE shells, 64² and 128²): peak centre
# deflection 59.0 mm at 1.52 ms, mean 57.3 mm over 2.5–5 ms. Deflection is along -z here
# (pressure pushes against the +z fiber); the reference's w is positive.
title: Seed 4.1 simply supported plate under step pressure, 5 x 5 particles
materials:
  al: {E: 69e9, nu: 0.3, density: 2700, yield_stress: 2.068e8, hardening: 0}
geometry:
  - {type: plate, name: plate, size: [0.254, 0.254], origin: [0, 0, 0], thickness: 6.35e-3,
     material: al}
resolution: {spacing: 0.0635}   # 0.254 / 4: 5 x 5 particles
boundary_conditions:
  - {type: simply_supported, set: plate.edges}
  # mid-side particles (x or y = 0.127 m): the in-plane displacement normal to the symmetry line
  - {type: fix, dofs: [ux], box: [0.122, -0.001, -0.001, 0.132, 0.001, 0.001]}
  - {type: fix, dofs: [ux], box: [0.122, 0.253, -0.001, 0.132, 0.255, 0.001]}
  - {type: fix, dofs: [uy], box: [-0.001, 0.122, -0.001, 0.001, 0.132, 0.001]}
  - {type: fix, dofs: [uy], box: [0.253, 0.122, -0.001, 0.255, 0.132, 0.001]}
loads:
  - {type: pressure, magnitude: 2.07e6, curve: step, components: [plate], follower: true}
output:
  interval: 2.5e-4
  history_interval: 5e-6     # the reference samples every 5 µs
  fields: [displacement, plastic_strain, mises]
  gauges:
    - {name: centre, position: [0.127, 0.127, 0]}
    - {name: quarter, position: [0.0635, 0.0635, 0]}   # x = y = a/4 (nearest particle)
solver: {analysis: dynamic, end_time: 5e-3, thickness_points: 3, support_factor: 2.0}
