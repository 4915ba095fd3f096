# Peng et al. (2019), Section 4.2: Morino, Leech & Witmer's 120° cylindrical panel under a
# velocity impulse, fine model: 2251 particles (the seed: 2242), unstructured quads.
# Frame as the FE reference (tests/validation/reference-data/morino-panel/README.md): cylinder axis = z,
# crown (θ = 0) at x = 0, y = +R; vertical = y. 6061-T6, elastic–perfectly plastic.
# Supports as the FE reference: curved ends z = 0, L: all translations fixed, rotations free
# (a shiprk 'simply_supported' would fix only the translation along the fiber); straight sides
# θ = ±60°: clamped. Initial velocity 143.51 m/s toward the axis on the particles with
# 0.029955 ≤ z ≤ 0.289065 m and |θ| ≤ 30° (y ≥ R cos 30°). Like the FE's node-based velocity,
# the particle-based velocity over-applies the impulse on coarse models (docs/validation.md
# gives the applied kinetic energy against the nominal 1768.65 J).
# Reference: crown gauge near z = 0.167 m, FE 64 x 112 QEPH: peak uy = -33.28 mm at 0.388 ms,
# mean -29.74 mm over 0.6–1.0 ms.
title: Seed 4.2 Morino cylindrical panel under velocity impulse, fine
geometry:
  # The 120° panel, mid-surface radius 0.074613 m, length 0.31902 m (morino-panel.geo).
  - {type: geo, name: panel, file: morino-panel.geo, thickness: 3.175e-3,
     material: aluminium_6061_t6}
resolution: {spacing: 0.00479}   # gives 2251 particles (unstructured; the seed: 2242)
boundary_conditions:
  # curved ends z = 0 and z = L
  - {type: fix, dofs: translations, box: [-1, -1, -1e-5, 1, 1, 1e-5]}
  - {type: fix, dofs: translations, box: [-1, -1, 0.319010, 1, 1, 0.319030]}
  # straight sides θ = ±60° (x = ±R sin 60° = ±0.0646168, y = R cos 60° = 0.0373065)
  - {type: clamped, box: [-0.0646268, 0.0372965, -1, -0.0646068, 0.0373165, 1]}
  - {type: clamped, box: [0.0646068, 0.0372965, -1, 0.0646268, 0.0373165, 1]}
initial_conditions:
  # normal_speed follows the fiber, which points away from the axis: negative = inward
  - {type: velocity, normal_speed: -143.51, box: [-1, 0.064610, 0.029954, 1, 1, 0.289066]}
output:
  interval: 5e-5
  history_interval: 1e-6
  fields: [displacement, plastic_strain, mises]
  gauges:
    - {name: crown_z167, position: [0, 0.074613, 0.167]}   # the seed's gauge
    - {name: crown_mid, position: [0, 0.074613, 0.15951]}  # z = L/2
solver: {analysis: dynamic, end_time: 1e-3, thickness_points: 5, support_factor: 2.0}
