#include "fem_reference/constitutive.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "fem_reference/voigt.hpp"
#include "wood/failure_criterion.hpp"

namespace fem_reference {

std::array<CompressionHardening, 3> compression_laws(const wood::Material& material) {
  // Cell-wall density rho_s = 1500 kg/m^3 and the densification strain alpha_D = 1 - 1.4 rho /
  // rho_s of Gibson & Ashby (Cellular Solids, 1997; constitutive.hpp A, as recalled).
  constexpr double rho_s = 1500.0;
  const double alpha_D = std::max(0.0, 1 - 1.4 * material.density / rho_s);
  // Plateau slope H_p = k_plateau_slope E of the axis (constitutive.hpp A).
  const auto& e = material.elastic;
  std::array<CompressionHardening, 3> laws;
  laws[0] = {material.strength.f_c0, k_plateau_slope * e.E_L, 1.0, 0.0};  // L: no densification
  laws[0].densification_strain = std::numeric_limits<double>::infinity();
  laws[1] = {material.strength.f_c90, k_plateau_slope * e.E_R, alpha_D, e.E_R};  // H_d [assumption]
  laws[2] = {material.strength.f_c90, k_plateau_slope * e.E_T, alpha_D, e.E_T};
  return laws;
}

PlasticUpdate compression_return_mapping(const DamageModel& model, const wood::Vector6d& gamma,
                                         std::array<double, 3>& plastic_strain) {
  // Closest-point projection onto the per-axis surfaces phi_a = -s_a - k_a(alpha_a) <= 0
  // (constitutive.hpp A; Simo & Hughes 1998 sec. 5.2). Notation: s = s_tr + C0 P dgamma, where
  // s_tr = C0 (gamma - eps_p,n) and P dgamma = sum_a dgamma_a e_a (the plastic strain moves by
  // -dgamma_a along axis a, so the stress gets less compressive).
  const std::array<double, 3> eps_p_n = plastic_strain;
  wood::Vector6d elastic = gamma;
  for (int a = 0; a < 3; ++a) elastic[a] -= eps_p_n[static_cast<std::size_t>(a)];
  const wood::Vector6d s_trial = model.C0 * elastic;
  PlasticUpdate u;
  u.stress = s_trial;
  u.tangent = model.C0;
  const auto alpha_n = [&](int a) { return -eps_p_n[static_cast<std::size_t>(a)]; };
  const auto& law = model.compression;
  std::array<bool, 3> active{};
  bool any = false;
  for (int a = 0; a < 3; ++a) {
    active[static_cast<std::size_t>(a)] =
        -s_trial[a] - law[static_cast<std::size_t>(a)].stress(alpha_n(a)) > 0;
    any = any || active[static_cast<std::size_t>(a)];
  }
  if (!any) return u;
  Eigen::Vector3d dgamma = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J;  // C0_AA + diag(k'_A), identity rows for inactive axes
  // Active-set iteration: solve on the set, drop an axis whose dgamma came out negative, add one
  // that the solution violates. At most 2^3 distinct sets, so 16 passes always suffice.
  for (int pass = 0; pass < 16; ++pass) {
    // Local Newton on R_a = -s_a - k_a(alpha_n,a + dgamma_a) = 0 over the active axes; k is
    // piecewise linear, so it ends as soon as no axis crosses its kink.
    for (int it = 0; it < 20; ++it) {
      Eigen::Vector3d R = Eigen::Vector3d::Zero();
      J.setIdentity();
      const wood::Vector6d s = s_trial + model.C0.leftCols<3>() * dgamma;
      for (int a = 0; a < 3; ++a) {
        if (!active[static_cast<std::size_t>(a)]) continue;
        const auto& k = law[static_cast<std::size_t>(a)];
        R[a] = -s[a] - k.stress(alpha_n(a) + dgamma[a]);
        for (int b = 0; b < 3; ++b)
          if (active[static_cast<std::size_t>(b)]) J(a, b) = model.C0(a, b);
        J(a, a) += k.slope(alpha_n(a) + dgamma[a]);
      }
      const Eigen::Vector3d step = J.partialPivLu().solve(R);
      dgamma += step;
      if (step.norm() <= 1e-15 * (1 + dgamma.norm())) break;
    }
    bool changed = false;
    for (int a = 0; a < 3; ++a)
      if (active[static_cast<std::size_t>(a)] && dgamma[a] < 0) {
        active[static_cast<std::size_t>(a)] = false;
        dgamma[a] = 0;
        changed = true;
      }
    if (!changed) {
      const wood::Vector6d s = s_trial + model.C0.leftCols<3>() * dgamma;
      for (int a = 0; a < 3; ++a)
        if (!active[static_cast<std::size_t>(a)] &&
            -s[a] - law[static_cast<std::size_t>(a)].stress(alpha_n(a)) > 1e-12 * law[0].yield) {
          active[static_cast<std::size_t>(a)] = true;
          changed = true;
        }
    }
    if (!changed) break;
  }
  u.stress = s_trial + model.C0.leftCols<3>() * dgamma;
  for (int a = 0; a < 3; ++a) plastic_strain[static_cast<std::size_t>(a)] -= dgamma[a];
  // Consistent tangent C_ep = C0 - C0 P_A (C0_AA + diag k'_A)^-1 P_A^T C0 (Simo & Hughes eq.
  // 5.2.25 for linear surfaces): with J as assembled above, J^-1 restricted to A.
  Eigen::Matrix<double, 6, 3> CP = Eigen::Matrix<double, 6, 3>::Zero();
  for (int a = 0; a < 3; ++a)
    if (active[static_cast<std::size_t>(a)]) CP.col(a) = model.C0.col(a);
  J.setIdentity();
  for (int a = 0; a < 3; ++a) {
    if (!active[static_cast<std::size_t>(a)]) continue;
    u.yielding = true;
    for (int b = 0; b < 3; ++b)
      if (active[static_cast<std::size_t>(b)]) J(a, b) = model.C0(a, b);
    J(a, a) += law[static_cast<std::size_t>(a)].slope(alpha_n(a) + dgamma[a]);
  }
  u.tangent = model.C0 - CP * J.inverse() * CP.transpose();
  return u;
}

namespace {

dealii::SymmetricTensor<2, 3> to_world(const dealii::SymmetricTensor<2, 3>& t_mat,
                                       const dealii::Tensor<2, 3>& Q) {
  const dealii::Tensor<2, 3> w = Q * static_cast<dealii::Tensor<2, 3>>(t_mat) * transpose(Q);
  return dealii::symmetrize(w);
}

}  // namespace

namespace {

/// Matrix-shear index on the compression side (constitutive.hpp B2): Hashin's matrix-compression
/// index without the normal-stress terms, q_RT + a.
double matrix_shear_index(const wood::Vector6d& s, const wood::Strengths& f) {
  const auto sq = [](double x) { return x * x; };
  return sq(s[wood::vLR] / f.f_vLR) + sq(s[wood::vLT] / f.f_vLT) +
         (sq(s[wood::vRT]) - s[wood::vR] * s[wood::vT]) / sq(f.f_vRT);
}

/// The mode indices of B2 at the effective stress s~.
std::array<double, n_modes> mode_indices(const wood::Vector6d& s, const wood::Strengths& f) {
  const wood::FailureIndices F = wood::failure_indices(s, f);
  const bool transverse_compression = s[wood::vR] + s[wood::vT] < 0;
  return {
      {F.fibre_tension, F.matrix_tension, transverse_compression ? matrix_shear_index(s, f) : 0.0}};
}

/// Stress and tangent (C_ep, or the secant C(d) where damaged) of the law at `strain`
/// (constitutive.hpp A, B1-6).
ConstitutiveResponse secant_response(const DamageModel& model,
                                     const dealii::SymmetricTensor<2, 3>& strain,
                                     const PointHistory& committed, PointHistory& trial,
                                     const double dt) {
  trial = committed;
  trial.degraded = false;
  ConstitutiveResponse r;
  if (!model.damage || !committed.damageable) {
    r.tangent = committed.C_world;
    r.stress = committed.C_world * strain;
    r.stored_energy = 0.5 * (r.stress * strain);
    trial.stress = r.stress;
    return r;
  }
  // A. Plastic return mapping in the effective stress space; gamma below is the elastic strain.
  const wood::Vector6d gamma_total = strain_to_voigt(to_material_frame(strain, committed.Q));
  const PlasticUpdate plastic =
      compression_return_mapping(model, gamma_total, trial.plastic_strain);
  wood::Vector6d gamma = gamma_total;
  for (int a = 0; a < 3; ++a) gamma[a] -= trial.plastic_strain[static_cast<std::size_t>(a)];
  const auto elastic_response = [&]() {
    r.stress = to_world(stress_from_voigt(plastic.stress), committed.Q);
    r.tangent = plastic.yielding
                    ? rotate_to_world(stiffness_from_voigt(plastic.tangent), committed.Q)
                    : committed.C_world;
    r.stored_energy = 0.5 * plastic.stress.dot(gamma);
    trial.stress = r.stress;
    return r;
  };
  const double eta = model.viscosity_s;
  // Stress of the damaged material for damage d: MLT compliance (item 6), C(d) = S(d)^-1.
  struct Degraded {
    wood::Matrix6d C;
    wood::Vector6d stress, effective;
  };
  const auto degrade = [&](const std::array<double, n_modes>& d, bool fibre_tension_side,
                           bool matrix_tension_side) {
    const double d_f = fibre_tension_side ? d[fibre_tension] : 0.0;
    const double d_m = matrix_tension_side ? d[matrix_tension] : 0.0;
    const double d_q = 1 - (1 - d[matrix_tension]) * (1 - d[matrix_shear]);
    const double d_s = 1 - (1 - d[0]) * (1 - d[1]) * (1 - d[2]);
    const double m[6] = {1 - d_f, 1 - d_m, 1 - d_m, 1 - d_q, 1 - d_s, 1 - d_s};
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
  // Item 4: r_f of mode m, whose matrix modes act along material axis `axis` (1 = R, 2 = T).
  const auto softening_ratio = [&](int m, int axis) {
    const bool fibre = m == fibre_tension;
    const double f = fibre ? model.strength.f_t0 : model.strength.f_t90;
    const double G = fibre ? model.energy.G_f0 : model.energy.G_f90;
    const int a = fibre ? 0 : axis;
    const double E = fibre ? model.E_L : (a == 1 ? model.E_R : model.E_T);
    return crack_band_ratio(G, E, f, committed.width[static_cast<std::size_t>(a)]);
  };
  // Items 4-5: the damage of mode m at threshold kappa, never below the committed one.
  const auto damage_at = [&](int m, double kappa, int axis) {
    const double d_rate_free = damage_of_kappa(kappa, softening_ratio(m, axis));
    // 5. Duvaut-Lions (Lapczyk & Hurtado 2007, eq. 22), backward Euler over the step.
    const double d_v =
        eta > 0 && dt > 0 ? (dt * d_rate_free + eta * committed.d[m]) / (dt + eta) : d_rate_free;
    return std::min(std::max(d_v, committed.d[m]), model.d_max);
  };
  // The response where some damage acts: the degraded stress and the secant tangent C(d).
  const auto damaged_response = [&](const Degraded& g) {
    trial.degraded = true;
    r.stress = to_world(stress_from_voigt(g.stress), committed.Q);
    r.tangent = rotate_to_world(stiffness_from_voigt(g.C), committed.Q);
    r.stored_energy = 0.5 * g.stress.dot(gamma);
    trial.stress = r.stress;
    return r;
  };
  // The mode of the largest damage of the trial history, -1 if none.
  const auto set_failed_mode = [&]() {
    trial.failed_mode = -1;
    double largest = 0;
    for (int m = 0; m < n_modes; ++m)
      if (trial.d[m] > largest) {
        largest = trial.d[m];
        trial.failed_mode = m;
      }
  };
  const auto dominant_transverse_axis = [](const wood::Vector6d& s) {
    return std::abs(s[wood::vR]) >= std::abs(s[wood::vT]) ? 1 : 2;
  };
  const wood::Vector6d& s0 = plastic.stress;  // = C0 gamma
  bool ft_side = s0[wood::vL] >= 0, mt_side = s0[wood::vR] + s0[wood::vT] >= 0;
  if (model.implex) {
    // 7. The stress with the extrapolated damage d~; the thresholds updated implicitly.
    std::array<double, n_modes> d_ex = committed.d;
    int axis = committed.matrix_axis;
    bool any = false;
    for (int m = 0; m < n_modes; ++m) {
      const double kappa_ex = committed.kappa[m] + dt * committed.kappa_rate[m];
      if (kappa_ex <= 1) continue;
      if (m != fibre_tension && axis == 0) axis = dominant_transverse_axis(s0);
      d_ex[m] = damage_at(m, kappa_ex, axis);
    }
    for (int m = 0; m < n_modes; ++m) any = any || d_ex[m] > 0;
    wood::Vector6d effective = s0;
    Degraded g;
    if (any) {
      // The fibre side from the damaged stress, as in the implicit iteration below; the matrix
      // side of the last converged step (item 7).
      g = degrade(d_ex, ft_side, committed.matrix_open);
      if (const bool ft = g.stress[wood::vL] >= 0; ft != ft_side)
        g = degrade(d_ex, ft, committed.matrix_open);
      effective = g.effective;
    }
    const wood::Vector6d& now = any ? g.stress : s0;
    trial.matrix_open = now[wood::vR] + now[wood::vT] >= 0;
    const std::array<double, n_modes> index = mode_indices(effective, model.strength);
    if (trial.matrix_axis == 0 && (index[matrix_tension] >= 1 || index[matrix_shear] >= 1))
      trial.matrix_axis = axis != 0 ? axis : dominant_transverse_axis(effective);
    for (int m = 0; m < n_modes; ++m) {
      trial.kappa[m] = std::max(committed.kappa[m], std::sqrt(std::max(index[m], 0.0)));
      trial.kappa_rate[m] = dt > 0 ? (trial.kappa[m] - committed.kappa[m]) / dt : 0.0;
      if (trial.kappa[m] > 1) trial.d[m] = damage_at(m, trial.kappa[m], trial.matrix_axis);
    }
    set_failed_mode();
    return any ? damaged_response(g) : elastic_response();
  }
  // Local fixed point d -> s~(d) -> kappa -> d, started from the committed damage. The criterion
  // and the thresholds are evaluated on the effective stress of the damage being solved for.
  std::array<double, n_modes> d = committed.d;
  if (!committed.damaged()) {
    // Undamaged so far: s~ = C0 eps_e exactly; stay undamaged while every index is below 1.
    const std::array<double, n_modes> index = mode_indices(s0, model.strength);
    if (index[0] < 1 && index[1] < 1 && index[2] < 1) {
      for (int m = 0; m < n_modes; ++m)
        trial.kappa[m] = std::max(committed.kappa[m], std::sqrt(std::max(index[m], 0.0)));
      return elastic_response();
    }
  }
  Degraded g = degrade(d, ft_side, mt_side);
  for (int iteration = 0; iteration < 50; ++iteration) {
    ft_side = g.stress[wood::vL] >= 0;
    mt_side = g.stress[wood::vR] + g.stress[wood::vT] >= 0;
    // 2-3. Mode indices and equivalent stretches.
    const std::array<double, n_modes> index = mode_indices(g.effective, model.strength);
    if (trial.matrix_axis == 0 && (index[matrix_tension] >= 1 || index[matrix_shear] >= 1))
      trial.matrix_axis = dominant_transverse_axis(g.effective);
    std::array<double, n_modes> d_new = committed.d;
    for (int m = 0; m < n_modes; ++m) {
      trial.kappa[m] = std::max(committed.kappa[m], std::sqrt(std::max(index[m], 0.0)));
      if (trial.kappa[m] > 1) d_new[m] = damage_at(m, trial.kappa[m], trial.matrix_axis);
    }
    double change = 0;
    for (int m = 0; m < n_modes; ++m) change = std::max(change, std::abs(d_new[m] - d[m]));
    d = d_new;
    if (change == 0 && iteration > 0) break;
    g = degrade(d, ft_side, mt_side);
    if (change < 1e-13) break;
  }
  trial.d = d;
  set_failed_mode();
  // Secant tangent: C(d) with d frozen at this iterate.
  return trial.damaged() ? damaged_response(g) : elastic_response();
}

}  // namespace

ConstitutiveResponse evaluate(const DamageModel& model, const dealii::SymmetricTensor<2, 3>& strain,
                              const PointHistory& committed, PointHistory& trial, const double dt,
                              const bool need_tangent) {
  ConstitutiveResponse r = secant_response(model, strain, committed, trial, dt);
  // Undamaged points have their exact tangent already (C0 or C_ep, constitutive.hpp A).
  if (!need_tangent || !model.consistent_tangent || !trial.degraded) return r;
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
