# Reduced warship for tests (docs/ship-models.md): the scene of warship.yaml at 1.5 m spacing
# with only the three bulkheads round amidships, one lower deck, the centre girder and a few
# stiffeners: about 10 000 particles, 5 ms. (A block cut between two bulkheads is not
# expressible with the hull keys; the whole coarse ship keeps the same shell, junctions and load.)
title: DTMB 5415 warship, reduced (1.5 m spacing, 5 ms)
# Tearing: a stress point whose every thickness point reaches the failure strain is eroded
# (docs/erosion.md). The value follows the element-size rule of the GL collision
# guidelines, eps_f = 0.056 + 0.54 t/l_e, with t = 12 mm and l_e = the spacing (1.5 m): 0.06.
materials:
  hull_steel: {base: low_alloy_steel, failure_strain: 0.06}
geometry:
  - type: hull
    name: ship
    form: dtmb5415
    file: ../geometry/dtmb5415/ship_5415.igs
    scale: 24.83
    depth: 10.0
    deck_heights: [5.0, 10.0]
    bulkhead_positions: [56, 71, 86]
    girder_positions: [0]
    # Large stiffeners: web frames mid-way in the compartments round amidships. The bottom
    # longitudinals and side stringers of warship.yaml (0.4-0.5 m webs) are left out: at 1.5 m
    # spacing a web narrower than the spacing has one row of particles across, and its RK
    # functions give a negative lumped mass at the web's end (the solver refuses the model).
    frame_positions: [48.5, 63.5, 78.5, 93.5]
    frame_web_height: 1.0
    thickness: {shell: 0.012, default: 0.007}
    material: hull_steel
resolution:
  spacing: 1.5
loads:
  # The box keeps the load to the wetted plating within 55 m of the charge: the far-field law
  # ends at 240 R0 = 59 m (beyond it the pressure is below 2% of the keel's anyway).
  - {type: underwater_shock, charge_mass: 100, charge_position: [71.0, 0.0, -2.5],
     waterline: 6.15, fsi: false,
     box: [16, -20, -1, 126, 20, 6.15]}
output:
  history_interval: 1e-5
  gauges:
    - {name: keel_amidships, position: [71.0, 0.0, 0.0]}
# Rotational inertia scaling (docs/solver.md): without it the 7 mm plating's fiber rotation sets
# a stable step of about 1.4e-6 s; with it the step follows the translational one. Margin 2: the
# fiber modes sit at half the translational frequency, so crushed cells (stiffer as they shrink)
# stay under the step (as in warship.yaml; docs/ship-models.md).
solver: {analysis: dynamic, end_time: 5e-3, rotational_inertia_scaling: true,
         rotational_inertia_margin: 2}
