# The default model of `scripts/demo`: the §4.1 plate of Peng et al. (2019).
# A 0.254 m square aluminium plate, 6.35 mm thick, simply supported with in-plane freedom,
# under a 2.07 MPa step pressure (about 2.7x its collapse pressure): large deflection, plastic.
# Reference: FE shells (tests/validation/reference-data/plate-step-pressure/) peak 59.0 mm at 1.52 ms,
# then oscillate about 57.3 mm.
title: Simply supported plate under step pressure (seed 4.1), 27 x 27 particles
materials:
  al: {E: 69e9, nu: 0.3, density: 2700, yield_stress: 2.068e8, hardening: 0}
geometry:
  - {type: plate, name: plate, size: [0.254, 0.254], origin: [0, 0, 0], thickness: 6.35e-3,
     material: al}
resolution: {spacing: 9.76923e-3}   # 0.254 / 26: 27 x 27 particles, the seed's finest plate
boundary_conditions:
  # transverse displacement zero on the edges; in-plane motion free
  - {type: simply_supported, set: plate.edges}
  # in-plane rigid-body modes removed at the mid-side particles, consistent with symmetry;
  # 'nearest' holds at every spacing (an odd number of spacings has no particle mid-side)
  - {type: fix, dofs: [ux], nearest: [0.127, 0, 0]}
  - {type: fix, dofs: [ux], nearest: [0.127, 0.254, 0]}
  - {type: fix, dofs: [uy], nearest: [0, 0.127, 0]}
  - {type: fix, dofs: [uy], nearest: [0.254, 0.127, 0]}
loads:
  - {type: pressure, magnitude: 2.07e6, curve: step, components: [plate], follower: true}
output:
  interval: 2.5e-4
  history_interval: 1e-5
  gauges:
    - {name: centre, position: [0.127, 0.127, 0]}
    - {name: quarter, position: [0.0635, 0.0635, 0]}
solver: {analysis: dynamic, end_time: 5e-3, thickness_points: 3, support_factor: 2.0}
