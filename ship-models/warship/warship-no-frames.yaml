# Scene economy (docs/ship-models.md "Scene economy"): warship.yaml without its web frames,
# to 30 ms, for the comparison with the full model (raise end_time for the full 200 ms).
# Peng et al. (2019), Section 4.6: a warship under an underwater shock wave. Hull: DTMB 5415 at full
# scale (LPP 142 m) rebuilt by the `hull` generator from ship-models/geometry/dtmb5415 (see
# docs/ship-models.md). Hull coordinates: x forward from the aft perpendicular (amidships at
# x = 71 m), y to the side, z up from the keel (baseline); design waterline z = 6.15 m.
# "Large stiffeners and main bulkheads only": 13 transverse bulkheads, two lower decks, a centre
# girder and two pairs of side girders, 7 web frames (no longitudinals or stringers: see below).
# Outer shell 12 mm, other plating 7 mm, low-alloy steel, tearing at the failure strain.
title: DTMB 5415 warship under a 100 kg TNT underwater shock below amidships (seed 4.6)
# Tearing: a stress point whose every thickness point reaches the failure strain is eroded
# (docs/erosion.md). The value follows the element-size rule of the GL collision
# guidelines, eps_f = 0.056 + 0.54 t/l_e, with t = 12 mm and l_e = the spacing (0.4 m): 0.07.
materials:
  hull_steel: {base: low_alloy_steel, failure_strain: 0.07}
geometry:
  - type: hull
    name: ship
    form: dtmb5415
    file: ../geometry/dtmb5415/ship_5415.igs
    scale: 24.83
    depth: 10.0                  # main deck [m above keel]; the file's lowest sheer is 10.1 m
    deck_heights: [3.6, 7.0, 10.0]
    # Amidships (x = 71) lies mid-way in the 12 m compartment 65 … 77.
    bulkhead_positions: [6, 16, 26, 36, 46, 56, 65, 77, 87, 98, 109, 120, 130]
    girder_positions: [0, 3.5, 7.0]   # centre girder and side girders at |y| = 3.5, 7 m
    # Large stiffeners (flat bars, docs/mesher.md "Hull stiffening"): web frames of 0.6 m mid-way
    # in the compartments where they fit (at x = 21, 41, 92.5, 103.5, 114.5 m the side girder at
    # |y| = 7 m meets the 3.6 m deck less than a web height from the shell, or the section is too
    # narrow: the generator would report and skip them). The 0.5 m bottom longitudinals and side
    # stringer of earlier versions are left out (docs/ship-models.md, "Warship"): at 0.4 m
    # spacing their webs are one cell across, they set the stable step (9.6e-6 s against
    # 1.4e-5 s without them), and under the blast their cells inverted within 1.6 ms.
    frame_positions: []         # scene economy: no web frames
    frame_web_height: 0.6
    thickness: {shell: 0.012, default: 0.007}
    material: hull_steel
resolution:
  spacing: 0.4
loads:
  # 100 kg TNT 2.5 m below the keel at amidships: R/R0 = 2.5/0.246 = 10.2 charge radii, inside
  # the range (6–12 R0) of the Zamyshlyaev–Yakovlev law, no near-field extrapolation needed.
  # The box keeps the load to the wetted plating within 55 m of the charge: the far-field law
  # ends at 240 R0 = 59 m (beyond it the pressure is below 2% of the keel's anyway).
  - {type: underwater_shock, charge_mass: 100, charge_position: [71.0, 0.0, -2.5],
     waterline: 6.15, fsi: false,
     box: [16, -20, -1, 126, 20, 6.15]}
output:
  interval: 1e-2                # 21 frames of 15 MB (contours every 10 ms)
  history_interval: 1e-5
  gauges:
    - {name: keel_amidships, position: [71.0, 0.0, 0.0]}
    - {name: bottom_3m, position: [71.0, 3.0, 0.0]}
    - {name: bottom_6m, position: [71.0, 6.0, 0.0]}
    - {name: bilge, position: [71.0, 7.83, 2.15]}   # on the bilge plating
# Rotational inertia scaling (docs/solver.md): without it the 7 mm plating's fiber rotation sets
# a stable step of about 1.4e-6 s; with it the step follows the translational one (1.4e-5 s;
# the seed's 1e-5 s would do too, but the step is left to the solver: 0.9 x stable).
# Margin 2: the inertia is scaled 4x further, so that the fiber modes sit at half the
# translational frequency. With margin 1 (fiber modes at the step's limit) the cells that the
# blast crushes, whose transverse-shear stiffness grows as they shrink, went unstable in their
# rotations: the rotational kinetic energy grew to 400 MJ by 200 ms with no load acting, and the
# internal energy fell below the plastic dissipation at 59 ms (docs/ship-models.md).
# Integration correction off: its set-up (a CG solve whose iterations grow with N) did not
# finish in 20 minutes on this model (docs/performance.md); the plain centroid rule
# is what the seed used.
solver: {analysis: dynamic, end_time: 0.03, rotational_inertia_scaling: true,
         rotational_inertia_margin: 2, integration_correction: false}
