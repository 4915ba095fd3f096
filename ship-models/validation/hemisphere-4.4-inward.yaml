# Peng et al. (2019), Section 4.4: pinched hemisphere with an 18° polar hole, isotropic
# hardening, quasi-static (dynamic relaxation) to F = 30 F0, F0 = 1e-3, in 30 load steps
# (the history's time column is the load factor λ = F/30 F0).
# Case 'inward': the forces on the x axis point inward (the classic pinch), those on the y axis outward.
# By the 4-fold symmetry of the problem the two cases must give the same load-point curves
# with the points swapped; on the unstructured mesh this checks mesh sensitivity.
# The problem is DIMENSIONLESS (R = 10, h = 0.5, E = 10, σy = 0.2, H = 9): the scene parser
# warns that a 0.5 thickness looks like millimetres; that warning is expected here. The density
# (1) only sets the pseudo-mass of the dynamic relaxation.
# Symmetry: the quarter model of the literature (hemisphere-quarter.geo, 0 ≤ azimuth ≤ 90°):
# symmetry conditions on the planes x = 0 and y = 0, uz fixed at the load point on +x (removes
# the rigid-body translation along z only), and half of each point force on the quarter (each
# load point lies on a symmetry plane).
title: Seed 4.4 pinched hemisphere, forces on x inward
materials:
  mat: {E: 10, nu: 0.2, density: 1, yield_stress: 0.2, hardening: 9}
geometry:
  - {type: geo, name: hs, file: hemisphere-quarter.geo, thickness: 0.5, material: mat}
resolution: {spacing: 0.2313}   # about 2883 particles on the quarter (the seed: 2883)
boundary_conditions:
  - {type: symmetry, normal: [1, 0, 0], box: [-0.001, -1, -1, 0.001, 11, 11]}
  - {type: symmetry, normal: [0, 1, 0], box: [-1, -0.001, -1, 11, 0.001, 11]}
  - {type: fix, dofs: [uz], box: [9.999, -0.001, -0.001, 10.001, 0.001, 0.001]}
loads:
  # half of F = 30 F0 = 0.03 at each load point of the quarter
  - {type: point_force, position: [10, 0, 0], force: [-1.5e-2, 0, 0], curve: constant}
  - {type: point_force, position: [0, 10, 0], force: [0, 1.5e-2, 0], curve: constant}
output:
  fields: [displacement, plastic_strain, mises]
  gauges:
    - {name: point_x, position: [10, 0, 0]}
    - {name: point_y, position: [0, 10, 0]}
solver: {analysis: quasi_static, end_time: 1.0, load_steps: 30, thickness_points: 5,
         support_factor: 2.0}
