#include "pbdwood/solver/group_failure.hpp"

#include "pbdwood/solver/group_strain.hpp"
#include "wood/failure_criterion.hpp"

namespace pbdwood {

wood::Matrix6d axis_moduli(const wood::OrthotropicElasticity& elastic) {
  return elastic.compliance().diagonal().cwiseInverse().asDiagonal();
}

void evaluate_group_failure(const Model& model, GroupFailure& out) {
  const int n = model.groups.size();
  out.strain.resize(6, n);
  out.stress.resize(6, n);
  out.index.resize(kFailureModes, n);
  out.critical_mode.resize(static_cast<std::size_t>(n));
  const wood::Matrix6d C = axis_moduli(model.material.elastic);
  const wood::Strengths& f = model.material.strength;
  // Rejects a material without every strength here, in the caller's thread, not inside the loop.
  (void)wood::failure_indices(wood::Vector6d::Zero(), f);
#pragma omp parallel for schedule(static)
  for (int g = 0; g < n; ++g) {
    const wood::Vector6d e = group_strain(model, g);
    const wood::Vector6d s = C * e;
    const wood::FailureIndices k = wood::failure_indices(s, f);
    out.strain.col(g) = e;
    out.stress.col(g) = s;
    out.index.col(g) << k.fibre_tension, k.fibre_compression, k.matrix_tension,
        k.matrix_compression;
    Eigen::Index mode = 0;
    out.index.col(g).maxCoeff(&mode);
    out.critical_mode[static_cast<std::size_t>(g)] = static_cast<signed char>(mode);
  }
}

}  // namespace pbdwood
