// The scene that `shiprk` prints as a starting point: Peng et al. (2019), Section 4.1, every
// section present and commented. A test parses it, so it cannot drift from the parser.
#include <string>

#include "shiprk/scene.hpp"

namespace shiprk {

std::string defaultSceneText() {
  return R"yaml(# shiprk scene: simply supported square plate under a step pressure (seed §4.1).
# SI units throughout: m, kg, s, Pa. Format: docs/scene-format.md.
title: Simply supported plate under step pressure (seed 4.1)

materials:
  # Elastic-perfectly plastic aluminium. Built-ins: normal_steel,
  # low_alloy_steel, aluminium_6061_t6 (use one directly, or as base: with overrides).
  al:
    E: 69e9               # Young's modulus [Pa]
    nu: 0.3               # Poisson's ratio [-]
    density: 2700         # [kg/m^3]
    yield_stress: 2.068e8 # initial yield stress kappa0 [Pa]; omit for a linear elastic material
    hardening: 0          # isotropic hardening modulus Ep [Pa]

geometry:
  # One flat plate in the z = 0 plane, 0.254 m square, fiber (normal) along +z.
  - type: plate
    name: plate
    size: [0.254, 0.254]  # [m]
    origin: [0, 0, 0]     # corner [m]
    thickness: 6.35e-3    # [m]
    material: al

resolution:
  spacing: 9.76923e-3     # particle spacing [m]: 27 x 27 particles over 0.254 m

boundary_conditions:
  # Transverse displacement zero on all four edges, in-plane motion free ("ss-movable").
  - {type: simply_supported, set: plate.edges}
  # Remove the in-plane rigid-body modes without restraining the plate: at the mid-side particle
  # of each edge, fix the displacement normal to the symmetry line through it.
  - {type: fix, dofs: [ux], box: [0.122, -0.001, -0.001, 0.132, 0.001, 0.001]}
  - {type: fix, dofs: [ux], box: [0.122, 0.253, -0.001, 0.132, 0.255, 0.001]}
  - {type: fix, dofs: [uy], box: [-0.001, 0.122, -0.001, 0.001, 0.132, 0.001]}
  - {type: fix, dofs: [uy], box: [0.253, 0.122, -0.001, 0.255, 0.132, 0.001]}

loads:
  # Uniform follower pressure, applied as a step at t = 0 and held [Pa]. Positive pressure
  # pushes against the fiber (here: downwards, -z).
  - {type: pressure, magnitude: 2.07e6, curve: step, components: [plate], follower: true}

output:
  interval: 1e-4          # time between field frames [s]
  history_interval: 1e-6  # time between gauge / energy samples [s]
  fields: [displacement, velocity, plastic_strain, mises]
  gauges:
    - {name: centre, position: [0.127, 0.127, 0]}
    - {name: quarter, position: [0.0635, 0.0635, 0]}

solver:
  analysis: dynamic       # explicit central differences
  end_time: 5e-3          # [s]
  safety_factor: 0.9      # fraction of the estimated stable time step
  thickness_points: 3     # Gauss points through the thickness: 2, 3 or 5
  support_factor: 2.0     # support radius a = support_factor x spacing
)yaml";
}

}  // namespace shiprk
