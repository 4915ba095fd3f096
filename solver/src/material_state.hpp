// The per-(stress point, thickness point) material states of a run: `stride` doubles each, laid
// out as shiprk/material_model.hpp describes (stress, equivalent plastic strain, the material's
// history, the failure criterion's history). The stride is the largest any material of the model
// needs (materialLayout), so point i starts at i × stride whatever its material.
#pragma once

#include <cstddef>
#include <iterator>
#include <vector>

#include "shiprk/material_model.hpp"

namespace shiprk {

/// One thickness point's state, by reference.
template <class T>
struct MaterialPointRef {
  T* stress;         ///< σ11, σ22, σ12, σ13, σ23 [Pa]
  T& plasticStrain;  ///< equivalent plastic strain r
  T* history;        ///< the material's history, then the failure criterion's
};

class MaterialStates {
 public:
  void assign(std::size_t points, int stride) {
    stride_ = stride;
    data_.assign(points * static_cast<std::size_t>(stride), 0.0);
  }
  std::size_t size() const { return stride_ > 0 ? data_.size() / stride_ : 0; }
  bool empty() const { return data_.empty(); }
  int stride() const { return stride_; }
  double* point(std::size_t i) { return &data_[i * stride_]; }
  const double* point(std::size_t i) const { return &data_[i * stride_]; }
  double plasticStrain(std::size_t i) const { return data_[i * stride_ + kPlasticStrainSlot]; }
  MaterialPointRef<double> operator[](std::size_t i) {
    double* p = point(i);
    return {p + kStressSlot, p[kPlasticStrainSlot], p + kHistorySlot};
  }
  MaterialPointRef<const double> operator[](std::size_t i) const {
    const double* p = point(i);
    return {p + kStressSlot, p[kPlasticStrainSlot], p + kHistorySlot};
  }
  std::vector<double>& data() { return data_; }
  const std::vector<double>& data() const { return data_; }

  template <class S, class T>
  class Iterator {
   public:
    Iterator(S* s, std::size_t i) : s_(s), i_(i) {}
    MaterialPointRef<T> operator*() const { return (*s_)[i_]; }
    Iterator& operator++() {
      ++i_;
      return *this;
    }
    bool operator!=(const Iterator& o) const { return i_ != o.i_; }

   private:
    S* s_;
    std::size_t i_;
  };
  Iterator<MaterialStates, double> begin() { return {this, 0}; }
  Iterator<MaterialStates, double> end() { return {this, size()}; }
  Iterator<const MaterialStates, const double> begin() const { return {this, 0}; }
  Iterator<const MaterialStates, const double> end() const { return {this, size()}; }

 private:
  int stride_ = 0;
  std::vector<double> data_;
};

}  // namespace shiprk
