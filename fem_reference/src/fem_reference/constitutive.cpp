#include "fem_reference/constitutive.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "fem_reference/voigt.hpp"
#include "wood/failure_criterion.hpp"

namespace fem_reference {

double crack_band_ratio(const double G, const double E, const double f, const double h) {
  // eps_f = 2 G / (f h) (crack band, Bazant & Oh 1983), eps_0 = f / E.
  return 2 * G * E / (f * f * h);
}

double damage_of_kappa(const double kappa, const double ratio, const double plateau_ratio,
                       const bool compression) {
  if (kappa <= 1) return 0;
  double g;  // sigma / f on the envelope, see constitutive.hpp item 4
  if (!compression) {
    g = kappa >= ratio ? 0.0 : (ratio - kappa) / (ratio - 1);
  } else {
    const double r_s = plateau_ratio + ratio;
    g = kappa <= plateau_ratio ? 1.0 : (kappa >= r_s ? 0.0 : (r_s - kappa) / ratio);
  }
  return 1 - g / kappa;  // secant: sigma = (1 - d) E eps
}

namespace {

dealii::SymmetricTensor<2, 3> to_world(const dealii::SymmetricTensor<2, 3>& t_mat,
                                       const dealii::Tensor<2, 3>& Q) {
  const dealii::Tensor<2, 3> w = Q * static_cast<dealii::Tensor<2, 3>>(t_mat) * transpose(Q);
  return dealii::symmetrize(w);
}

}  // namespace

namespace {

/// Stress and secant stiffness of the damage law at `strain` (constitutive.hpp items 1-6).
ConstitutiveResponse secant_response(const DamageModel& model,
                                     const dealii::SymmetricTensor<2, 3>& strain,
                                     const PointHistory& committed, PointHistory& trial,
                                     const double dt) {
  trial = committed;
  ConstitutiveResponse r;
  if (!model.damage || !committed.damageable) {
    r.tangent = committed.C_world;
    r.stress = committed.C_world * strain;
    trial.stress = r.stress;
    return r;
  }
  const wood::Vector6d gamma = strain_to_voigt(to_material_frame(strain, committed.Q));
  const double eta = model.viscosity_s;
  // Stress of the damaged material for damage d: MLT compliance (item 6), C(d) = S(d)^-1.
  struct Degraded {
    wood::Matrix6d C;
    wood::Vector6d stress, effective;
  };
  const auto degrade = [&](const std::array<double, 4>& d, bool fibre_tension_side,
                           bool matrix_tension_side) {
    const double d_f = fibre_tension_side ? d[fibre_tension] : d[fibre_compression];
    const double d_m = matrix_tension_side ? d[matrix_tension] : d[matrix_compression];
    const double d_s = 1 - (1 - d[0]) * (1 - d[1]) * (1 - d[2]) * (1 - d[3]);
    const double m[6] = {1 - d_f, 1 - d_m, 1 - d_m, 1 - d_m, 1 - d_s, 1 - d_s};
    wood::Matrix6d S = model.S0;
    for (int i = 0; i < 6; ++i) S(i, i) /= m[i];
    Degraded g;
    g.C = S.inverse();
    g.stress = g.C * gamma;
    // MLT effective stress s~ = M^-1 s, M = diag(1 - d): in uniaxial stress s~ = E eps, so the
    // criterion sees the strain-driven stress whatever the damage.
    for (int i = 0; i < 6; ++i) g.effective[i] = g.stress[i] / m[i];
    return g;
  };
  // Local fixed point d -> s~(d) -> kappa -> d, started from the committed damage. The criterion
  // and the thresholds are evaluated on the effective stress of the damage being solved for.
  std::array<double, 4> d = committed.d;
  wood::Vector6d s0 = model.C0 * gamma;
  bool ft_side = s0[wood::vL] >= 0, mt_side = s0[wood::vR] + s0[wood::vT] >= 0;
  if (!committed.damaged()) {
    // Undamaged so far: s~ = C0 eps exactly; stay elastic while every index is below 1.
    const wood::FailureIndices F = wood::failure_indices(s0, model.strength);
    const double index[4] = {F.fibre_tension, F.fibre_compression, F.matrix_tension,
                             F.matrix_compression};
    if (index[0] < 1 && index[1] < 1 && index[2] < 1 && index[3] < 1) {
      for (int m = 0; m < 4; ++m)
        trial.kappa[m] = std::max(committed.kappa[m], std::sqrt(std::max(index[m], 0.0)));
      r.tangent = committed.C_world;
      r.stress = committed.C_world * strain;
      trial.stress = r.stress;
      return r;
    }
  }
  Degraded g = degrade(d, ft_side, mt_side);
  for (int iteration = 0; iteration < 50; ++iteration) {
    ft_side = g.stress[wood::vL] >= 0;
    mt_side = g.stress[wood::vR] + g.stress[wood::vT] >= 0;
    // 2-3. Mode indices (shared criterion) and equivalent stretches.
    const wood::FailureIndices F = wood::failure_indices(g.effective, model.strength);
    const std::array<double, 4> index{
        {F.fibre_tension, F.fibre_compression, F.matrix_tension, F.matrix_compression}};
    if (trial.matrix_axis == 0 && (index[matrix_tension] >= 1 || index[matrix_compression] >= 1))
      trial.matrix_axis =
          std::abs(g.effective[wood::vR]) >= std::abs(g.effective[wood::vT]) ? 1 : 2;
    std::array<double, 4> d_new = committed.d;
    for (int m = 0; m < 4; ++m) {
      trial.kappa[m] = std::max(committed.kappa[m], std::sqrt(std::max(index[m], 0.0)));
      if (trial.kappa[m] <= 1) continue;
      const bool fibre = m == fibre_tension || m == fibre_compression;
      const bool compression = m == fibre_compression || m == matrix_compression;
      const double f = fibre ? (compression ? model.strength.f_c0 : model.strength.f_t0)
                             : (compression ? model.strength.f_c90 : model.strength.f_t90);
      const double G = fibre ? model.energy.G_f0 : model.energy.G_f90;
      const int axis = fibre ? 0 : trial.matrix_axis;
      const double E = fibre ? model.E_L : (axis == 1 ? model.E_R : model.E_T);
      const double h = committed.width[static_cast<std::size_t>(axis)];
      const double d_rate_free = damage_of_kappa(trial.kappa[m], crack_band_ratio(G, E, f, h),
                                                 model.plateau_ratio, compression);
      // 5. Duvaut-Lions (Lapczyk & Hurtado 2007, eq. 22), backward Euler over the step.
      const double d_v =
          eta > 0 && dt > 0 ? (dt * d_rate_free + eta * committed.d[m]) / (dt + eta) : d_rate_free;
      d_new[m] = std::min(std::max(d_v, committed.d[m]), model.d_max);
    }
    double change = 0;
    for (int m = 0; m < 4; ++m) change = std::max(change, std::abs(d_new[m] - d[m]));
    d = d_new;
    if (change == 0 && iteration > 0) break;
    g = degrade(d, ft_side, mt_side);
    if (change < 1e-13) break;
  }
  trial.d = d;
  trial.failed_mode = -1;
  double largest = 0;
  for (int m = 0; m < 4; ++m)
    if (d[m] > largest) {
      largest = d[m];
      trial.failed_mode = m;
    }
  if (!trial.damaged()) {
    r.tangent = committed.C_world;
    r.stress = committed.C_world * strain;
    trial.stress = r.stress;
    return r;
  }
  r.stress = to_world(stress_from_voigt(g.stress), committed.Q);
  // Secant tangent: C(d) with d frozen at this iterate.
  r.tangent = rotate_to_world(stiffness_from_voigt(g.C), committed.Q);
  trial.stress = r.stress;
  return r;
}

}  // namespace

ConstitutiveResponse evaluate(const DamageModel& model, const dealii::SymmetricTensor<2, 3>& strain,
                              const PointHistory& committed, PointHistory& trial, const double dt,
                              const bool need_tangent) {
  ConstitutiveResponse r = secant_response(model, strain, committed, trial, dt);
  if (!need_tangent || !model.consistent_tangent || !trial.damaged()) return r;
  // Algorithmic tangent d sigma / d eps of the discrete (backward Euler) update by forward
  // differences of the whole update, history fixed at `committed` (Miehe 1996, "Numerical
  // computation of algorithmic (consistent) tangent moduli in large-strain computational
  // inelasticity", CMAME 134:223, eq. 43 for the small-strain case). It carries the damage growth
  // d(d)/d(eps) that the secant C(d) leaves out, so Newton converges quadratically, but it is not
  // symmetric and, in softening, not positive definite (a direct solver is needed).
  // Step: 1e-7 of the strain scale (the larger of |eps| and the smallest strain at a strength,
  // f / E): the local fixed point is solved to 1e-13 in d, so the truncation error O(h) and the
  // round-off O(1e-13 / 1e-7) are both ~1e-6 relative.
  const double eps_scale =
      std::max(strain.norm(), std::min(model.strength.f_t90 / std::max(model.E_R, model.E_T),
                                       model.strength.f_t0 / model.E_L));
  const double h = 1e-7 * eps_scale;
  PointHistory scratch;
  dealii::SymmetricTensor<4, 3> tangent;
  for (unsigned int k = 0; k < 3; ++k)
    for (unsigned int l = k; l < 3; ++l) {
      dealii::SymmetricTensor<2, 3> e = strain;
      // For k != l, e[k][l] += h moves eps_kl and eps_lk together: d sigma = 2 T_ijkl h.
      e[k][l] += h;
      const dealii::SymmetricTensor<2, 3> ds =
          (secant_response(model, e, committed, scratch, dt).stress - r.stress) /
          (k == l ? h : 2 * h);
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = i; j < 3; ++j) tangent[i][j][k][l] = ds[i][j];
    }
  r.tangent = tangent;
  return r;
}

}  // namespace fem_reference
