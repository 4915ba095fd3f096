# Peng et al. (2019), Section 4.3: inflation of a simply supported square plate, quasi-static
# (dynamic relaxation), 49 x 49 particles. a = 1 m, h = 0.01 m, E = 69 GPa, ν = 0.3,
# σy = 248 MPa, perfectly plastic. Pressure of fixed direction (not a follower), P0 = 1e4 Pa,
# to 60 P0 in 60 load steps of 1 P0 (the history's time column is the load factor λ = P/60 P0).
# Supports: only u3 = 0 on the edges, in-plane motion free; the in-plane rigid-body modes are
# removed at the mid-side particles as in §4.1 (consistent with symmetry).
# Reference: small-deflection collapse p_c = 24 M0/a² = 1.488e5 Pa ≈ 14.9 P0 (M0 = σy h²/4,
# table A), then membrane stiffening.
title: Seed 4.3 square plate inflation, 49 x 49 particles
materials:
  al: {E: 69e9, nu: 0.3, density: 2700, yield_stress: 2.48e8, hardening: 0}
geometry:
  - {type: plate, name: plate, size: [1.0, 1.0], origin: [0, 0, 0], thickness: 0.01,
     material: al}
resolution: {spacing: 0.0208333333}   # 1 / 48: 49 x 49 particles
boundary_conditions:
  - {type: simply_supported, set: plate.edges}
  - {type: fix, dofs: [ux], box: [0.49, -0.001, -0.001, 0.51, 0.001, 0.001]}
  - {type: fix, dofs: [ux], box: [0.49, 0.999, -0.001, 0.51, 1.001, 0.001]}
  - {type: fix, dofs: [uy], box: [-0.001, 0.49, -0.001, 0.001, 0.51, 0.001]}
  - {type: fix, dofs: [uy], box: [0.999, 0.49, -0.001, 1.001, 0.51, 0.001]}
loads:
  - {type: pressure, magnitude: 6e5, curve: constant, components: [plate], follower: false}
output:
  fields: [displacement, plastic_strain, mises]
  gauges:
    - {name: centre, position: [0.5, 0.5, 0]}
    - {name: quarter, position: [0.25, 0.25, 0]}
solver: {analysis: quasi_static, end_time: 1.0, load_steps: 60, thickness_points: 5,
         support_factor: 2.0}
