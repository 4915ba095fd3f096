# Seed §4.6: DTMB 5415 hull (model-scale half hull, IGES in mm) at full scale under an underwater
# shock wave. The file path is relative to this scene's folder (tests/scenes/ in the checkout,
# the hull file ships in ship-models/geometry/).
title: DTMB 5415 under a 100 kg TNT underwater shock (seed 4.6)
geometry:
  - type: cad
    name: hull
    file: ../../ship-models/geometry/dtmb5415/ship_5415.igs
    units: mm
    scale: 24.83
    mirror: y
    heal: true
    thickness: 0.012
    material: low_alloy_steel
resolution:
  spacing: 0.4
  refine: [{sphere: {centre: [71, 0, -3], radius: 8}, spacing: 0.2}]
loads:
  - {type: underwater_shock, charge_mass: 100, charge_position: [71.0, 0.0, -10.0], waterline: 0.0, fsi: false}
output: {interval: 1e-3, history_interval: 1e-5, gauges: [{name: keel, position: [71, 0, -6.15]}]}
solver: {end_time: 0.2, time_step: 1e-5}
