# Reduced warship with a tabulated steel and the GL failure rule (docs/material.md §8, §9.2):
# the scene of warship-reduced.yaml (1.5 m spacing, about 8 000 particles, 5 ms) with the hull
# steel given as a flow curve and `failure: {type: gl}`, so that the failure strain follows each
# stress point's thickness and local spacing, eps_f = 0.056 + 0.54 t/l_e (GL collision rule),
# instead of one hand-computed value for the whole ship.
title: DTMB 5415 warship, reduced (1.5 m spacing, 5 ms), tabulated steel, GL failure
# The flow curve is illustrative, not a material test: a 390 MPa high-tensile steel (the yield
# stress of low_alloy_steel) with a yield plateau to r = 0.02 and then
# sigma_y = 780 MPa r^0.18 (about 390 MPa at r = 0.021), true stress against plastic strain; the
# rate scaling of low_alloy_steel (C = 3200 1/s, p = 5).
materials:
  hull_steel:
    type: tabulated
    E: 210e9
    nu: 0.3
    density: 7800
    flow_curve: [[0, 390e6], [0.02, 390e6], [0.05, 455e6], [0.1, 516e6], [0.2, 584e6],
                 [0.5, 689e6]]
    cowper_symonds: {C: 3200, p: 5}
    failure: {type: gl}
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
