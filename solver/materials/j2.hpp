// The `j2` material model (registry: solver/materials/registry.cpp; class J2Material in j2.cpp):
// shell J2 elasto-plasticity with σ33 = 0 built into the yield function (seed §3).
// Stress vector in the corotational local frame: σ = [σ11, σ22, σ12, σ13, σ23];
// strain vector with engineering shears: ε = [ε11, ε22, γ12, γ13, γ23].
// returnMap is a pure function on one thickness point so that a test can call it with numbers.
//
// The model (derivation in docs/material.md):
//   yield        f = ξᵀ P ξ − κ²,  ξ = σ − β,  P = [[1,−½,0],[−½,1,0],[0,0,3]] ⊕ diag(3,3)
//   flow         Δεᵖ = Δγ P ξ                      (engineering shears, = (3/2) Δγ dev ξ)
//   back stress  Δβ = H′ Δγ ξ                      (= 3-D Prager rule, see docs)
//   eq. strain   Δr = Δγ sqrt(ξᵀ P ξ)              (= sqrt(2/3 Δεᵖ:Δεᵖ), uniaxial Δr = Δεᵖ11)
//   flow stress  κ = (1 + (ṙ/C)^{1/p}) (κ0 + Ep r), ṙ = Δr/dt (C = 0: rate independent)
// solved by backward Euler; the return is closed form in the 45°-rotated basis.
#pragma once

#include <cstddef>

#include "shiprk/model.hpp"

namespace shiprk {

/// Per-thickness-point state.
struct MaterialState {
  double stress[5] = {0, 0, 0, 0, 0};      ///< [Pa]
  double backStress[5] = {0, 0, 0, 0, 0};  ///< [Pa]
  double plasticStrain = 0.0;              ///< accumulated equivalent plastic strain r
  double plasticStrainRate = 0.0;          ///< [1/s]
};

struct ReturnMapInfo {
  bool plastic = false;
  int iterations = 0;
  /// Plastic multiplier of Δεᵖ = Δγ P ξ [1/Pa] (0 for an elastic step).
  double deltaGamma = 0.0;
  /// Plastic work density over the increment, ½(σn + σn+1)·Δεᵖ [J/m³]. Midpoint so that
  /// trapezoidal strain work = Δ(elastic energy) + plasticWork holds exactly per step. With
  /// kinematic hardening it includes the part stored in the back stress (β̂ᵀPβ̂/(2H′), see docs).
  double plasticWork = 0.0;
};

/// Updates state for the strain increment dStrain over time dt [s] (dt ≥ 0; dt > 0 for a
/// plastic step of a rate-dependent material). Throws shiprk::Error for invalid material
/// parameters, negative or non-finite dt, non-finite strain or state.
ReturnMapInfo returnMap(const Material& material, const double dStrain[5], double dt,
                        MaterialState& state);

/// returnMap without the parameter check and without throwing, for the batch update and for
/// models built on this return (tabulated.cpp): false, with the reason in message (size bytes,
/// never allocated), for non-finite input or a failed return; state is then unchanged.
bool returnMapNoThrow(const Material& material, const double dStrain[5], double dt,
                      MaterialState& state, ReturnMapInfo& info, char* message, std::size_t size);

/// Von Mises stress of a local stress vector with σ33 = 0 [Pa].
double misesStress(const double stress[5]);

/// Algorithmic (consistent) tangent dσ/dε after the last returnMap, 5×5 row-major, for tests
/// and the quasi-static solver. Recomputed from the converged state.
void consistentTangent(const Material& material, const double dStrain[5], double dt,
                       const MaterialState& stateBefore, double tangent[25]);

/// Flow stress κ(r, ṙ) = (1 + (ṙ/C)^{1/p}) (κ0 + Ep r) [Pa]; infinite for an elastic material.
double flowStress(const Material& material, double plasticStrain, double plasticStrainRate);

/// Yield function f = (σ−β)ᵀ P (σ−β) − κ(r, ṙ)² of a state [Pa²] (≤ 0 inside; ≈ 0 after a
/// plastic return, relative to κ²).
double yieldFunction(const Material& material, const MaterialState& state);

/// Throws shiprk::Error naming the first invalid parameter of material (E > 0, −1 < ν < ½,
/// κ0 > 0, Ep ≥ 0, H′ ≥ 0, C ≥ 0, p > 0 when C > 0, k_s > 0). returnMap calls it.
void validateMaterial(const Material& material);

}  // namespace shiprk
