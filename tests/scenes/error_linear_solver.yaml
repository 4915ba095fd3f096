# expect: 9: solver.linear_solver: expected auto, umfpack or sparse_lu
geometry:
  - {type: plate, size: [1, 1], thickness: 0.01, material: normal_steel}
resolution: {spacing: 0.05}
loads: [{type: pressure, set: plate, magnitude: 1e3}]
solver:
  analysis: static
  end_time: 1.0
  linear_solver: pardiso
