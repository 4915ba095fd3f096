# The stiffened panel of tests/scenes/fe/panel.k (LS-DYNA, mm-t-s) imported as a geometry:
# its parts, thicknesses and materials come from the deck, the clamped edge is the deck's
# node set 1.
title: imported FE panel
geometry:
  - {type: fe_mesh, name: panel, file: panel.k, units: mm-t-s}
resolution: {spacing: 0.1}
boundary_conditions:
  - {type: clamped, set: panel.set_1}
loads:
  - {type: pressure, magnitude: 1e5, curve: step, components: [panel.part_1]}
solver: {end_time: 1e-4}
