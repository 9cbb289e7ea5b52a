// Constraint kernels and the stiffness mapping, against their defining formulas.
#include <gtest/gtest.h>

#include "pbdwood/constraints/cosserat.hpp"
#include "pbdwood/constraints/rotation_extraction.hpp"
#include "pbdwood/constraints/shape_matching.hpp"
#include "pbdwood/model/quaternion.hpp"
#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/prep/stiffness_mapping.hpp"
#include "pbdwood/solver/group_failure.hpp"
#include "pbdwood/solver/group_strain.hpp"
#include "scene_fixtures.hpp"

namespace pbdwood {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

TEST(RotationExtraction, RecoversThePolarRotation) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Matrix3d S;
  S << 2.0, 0.3, 0.1, 0.3, 1.5, -0.2, 0.1, -0.2, 1.1;  // symmetric positive definite
  Quaterniond q = Quaterniond::Identity();
  extract_rotation(R * S, q, 200);
  EXPECT_LT((q.toRotationMatrix() - R).norm(), 1e-10);
}

TEST(StretchShear, RigidProjectionRestoresLengthAndConservesMomentum) {
  Vector3d x0(0, 0, 0), x1(0, 0, 1.3);
  Quaterniond q = Quaterniond::Identity();  // d3 = z
  Vector3d lambda = Vector3d::Zero();
  const double w = 2.0;  // equal masses
  const Vector3d p_before = (x0 + x1) / w;
  for (int it = 0; it < 20; ++it)
    project_stretch_shear(x0, x1, w, w, q, 1.0, 1.0, Vector3d::Zero(), 1e-3, lambda);
  EXPECT_NEAR((x1 - x0).norm(), 1.0, 1e-12);
  EXPECT_LT(((x0 + x1) / w - p_before).norm(), 1e-14);
}

TEST(StretchShear, FrameTurnsTowardsTheSegment) {
  // Segment along x, frame d3 along z: the rigid projection must align d3 with the segment.
  Vector3d x0(0, 0, 0), x1(1, 0, 0);
  Quaterniond q = Quaterniond::Identity();
  Vector3d lambda = Vector3d::Zero();
  for (int it = 0; it < 200; ++it)
    project_stretch_shear(x0, x1, 0.0, 0.0, q, 1.0, 1.0, Vector3d::Zero(), 1e-3, lambda);
  EXPECT_LT((q * Vector3d::UnitZ() - Vector3d::UnitX()).norm(), 1e-8);
}

TEST(BendTwist, RigidProjectionRestoresRestDarbouxAndConservesAngularMomentum) {
  Quaterniond q0 = Quaterniond::Identity();
  Quaterniond q1(Eigen::AngleAxisd(0.2, Vector3d(0.3, -1, 0.5).normalized()));
  const Vector3d theta_sum_before = Vector3d::Zero();
  Vector3d lambda = Vector3d::Zero();
  for (int it = 0; it < 50; ++it)
    project_bend_twist(q0, 1.0, q1, 1.0, Vector3d::Zero(), Vector3d::Zero(), 1e-3, lambda);
  EXPECT_LT(rotation_difference(q1, q0).norm(), 1e-10);
  // Equal inertias: the two rotations are equal and opposite, so their sum (the total angular
  // impulse) stays zero: q0 and q1 meet half-way.
  const Quaterniond half(Eigen::AngleAxisd(0.1, Vector3d(0.3, -1, 0.5).normalized()));
  EXPECT_LT(rotation_difference(q0, half).norm(), 1e-3);
  (void)theta_sum_before;
}

TEST(OrientationCoupling, CompliantEquilibriumSplitsByCompliance) {
  // Fixed particle orientation, free edge: after convergence within one step, the edge is pulled
  // toward the goal by w / (w + alpha/dt^2) of the misfit.
  const Quaterniond qp = Quaterniond::Identity();
  Quaterniond qp_copy = qp;
  Quaterniond qe(Eigen::AngleAxisd(1e-3, Vector3d::UnitX()));
  Vector3d lambda = Vector3d::Zero();
  const double dt = 1e-2, alpha = 1e-4, w = 1.0;
  for (int it = 0; it < 100; ++it)
    project_orientation_coupling(qp_copy, 0.0, qe, w, Quaterniond::Identity(), alpha, dt, lambda);
  // XPBD converged: C + alpha~ lambda = 0 with C = -theta, theta the remaining misfit, and
  // qe moved by w lambda: misfit = theta0 - w lambda  =>  misfit = theta0 alpha~ / (w + alpha~).
  const double alpha_t = alpha / (dt * dt);
  EXPECT_NEAR(rotation_difference(qe, qp).x(), 1e-3 * alpha_t / (w + alpha_t), 1e-10);
}

TEST(StiffnessMapping, ReproducesTheLongitudinalModuli) {
  const wood::Material m = wood::material_preset("sitka-spruce");
  const StiffnessSplit s = default_stiffness_split(m.elastic);
  const Vector3d k = s.shape_matching_moduli;
  EXPECT_NEAR((k[0] + k[1]) / 4, m.elastic.G_LR, 1e-6 * m.elastic.G_LR);
  EXPECT_NEAR((k[0] + k[2]) / 4, m.elastic.G_LT, 1e-6 * m.elastic.G_LT);
  EXPECT_NEAR((k[1] + k[2]) / 2, (m.elastic.E_R + m.elastic.E_T) / 2, 1e-6 * m.elastic.E_R);
  EXPECT_NEAR(s.rod_modulus + k[0], m.elastic.E_L, 1e-9 * m.elastic.E_L);
}

/// Energy density of interior shape-matching groups under a homogeneous strain, against the
/// mapping psi = 1/2 sum_ab k_a eps_ab^2 that build/stiffness_mapping.hpp derives.
double interior_energy_density(const Model& model, const Eigen::Matrix3d& eps) {
  Model m = model;
  for (int i = 0; i < m.particles.size(); ++i)
    m.particles.x.col(i) = m.particles.rest_x.col(i) + eps * m.particles.rest_x.col(i);
  double energy = 0;
  int count = 0;
  for (int g = 0; g < m.groups.size(); ++g) {
    if (m.groups.offsets[g + 1] - m.groups.offsets[g] != 19) continue;  // interior only
    m.groups.rotation[g] = Quaterniond::Identity();
    energy += shape_matching_energy(m.groups, g, m.particles);
    ++count;
  }
  const double volume = m.cell_size.prod();
  return energy / (count * volume);
}

TEST(StiffnessMapping, ShapeMatchingEnergyMatchesTheDerivedModuli) {
  const wood::Scene scene = test::beam_scene("[0.06, 0.06, 0.06]", R"("end_time_s": 1)");
  Numerics n;
  n.spacing_m = 0.01;
  const Model model = build_lattice_model(scene, n);
  const Vector3d k = model.split.shape_matching_moduli;
  const double e = 1e-6;
  // Pure shear in the L-T plane: psi = (k_L + k_T) e^2 / 2 = 1/2 G (2e)^2 with G = (k_L + k_T)/4.
  Eigen::Matrix3d shear = Eigen::Matrix3d::Zero();
  shear(0, 2) = shear(2, 0) = e;
  EXPECT_NEAR(interior_energy_density(model, shear), 0.5 * (k[0] + k[2]) * e * e,
              1e-6 * k[0] * e * e);
  // Uniaxial strain along R: psi = k_R e^2 / 2.
  Eigen::Matrix3d stretch = Eigen::Matrix3d::Zero();
  stretch(1, 1) = e;
  EXPECT_NEAR(interior_energy_density(model, stretch), 0.5 * k[1] * e * e, 1e-6 * k[1] * e * e);
}

TEST(GroupStrain, HomogeneousStrainIsRecoveredInTheFibreFrame) {
  const wood::Scene scene = test::beam_scene("[0.05, 0.04, 0.03]", R"("end_time_s": 1)");
  Numerics n;
  n.spacing_m = 0.01;
  Model model = build_lattice_model(scene, n);
  Eigen::Matrix3d eps;
  eps << 1e-4, 2e-5, -3e-5, 2e-5, -5e-5, 1e-5, -3e-5, 1e-5, 7e-5;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.3, Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  for (int i = 0; i < model.particles.size(); ++i) {
    model.particles.x.col(i) =
        R * (model.particles.rest_x.col(i) + eps * model.particles.rest_x.col(i));
    model.particles.q[i] = Quaterniond(R);  // rotated from rest (particles.hpp)
  }
  for (int g = 0; g < model.groups.size(); ++g) {
    Vector3d c;
    extract_rotation(group_moment_matrix(model.groups, g, model.particles, c),
                     model.groups.rotation[g], 100);
    const wood::Vector6d v = group_strain(model, g);
    // Exact to first order in the strain: the co-rotated strain of F = R (I + eps) is eps +
    // O(eps^2).
    EXPECT_NEAR(v[0], eps(0, 0), 1e-7);
    EXPECT_NEAR(v[1], eps(1, 1), 1e-7);
    EXPECT_NEAR(v[2], eps(2, 2), 1e-7);
    EXPECT_NEAR(v[4], 2 * eps(0, 2), 1e-7);
  }
}

// A homogeneous deformation whose stress is uniaxial at one strength in the model, which has no
// Poisson coupling (group_failure.hpp): eps = diag(S) sigma, then turned rigidly. Every group's
// stress is that sigma in the fibre frame, and the index of the mode the
// strength belongs to is 1 (wood/failure_criterion.hpp: each index is 1 at its uniaxial
// strength), the others 0. The grain runs along y, so the fibre frame is not the world's.
TEST(GroupFailure, UniaxialStressAtEachStrengthGivesThatModeIndexOne) {
  const wood::Scene scene = wood::parse_scene(
      R"({"name": "oblique", "geometry": {"type": "box", "size": [0.03, 0.05, 0.04]},
          "fibers": {"type": "uniform", "L": [0, 1, 0], "R": [0, 0, 1]},
          "material": {"preset": "sitka-spruce"}, "end_time_s": 1})",
      "oblique.json");
  Numerics n;
  n.spacing_m = 0.01;
  Model model = build_lattice_model(scene, n);
  const wood::Strengths& f = model.material.strength;
  const Eigen::Matrix3d Q0 = model.fibre_frame.toRotationMatrix();  // world from fibre
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(0.4, Vector3d(1, -2, 3).normalized()).toRotationMatrix();
  struct Case {
    int axis;  ///< Voigt slot of the stress
    double stress;
    FailureMode mode;
  };
  for (const Case c :
       {Case{wood::vL, f.f_t0, fibre_tension}, Case{wood::vL, -f.f_c0, fibre_compression},
        Case{wood::vR, f.f_t90, matrix_tension}, Case{wood::vT, -f.f_c90, matrix_compression}}) {
    wood::Vector6d sigma = wood::Vector6d::Zero();
    sigma[c.axis] = c.stress;
    const wood::Vector6d e = axis_moduli(model.material.elastic).inverse() * sigma;
    const Eigen::Matrix3d strain_fibre = Eigen::Vector3d(e[0], e[1], e[2]).asDiagonal();
    const Eigen::Matrix3d F =
        turn * (Eigen::Matrix3d::Identity() + Q0 * strain_fibre * Q0.transpose());
    for (int i = 0; i < model.particles.size(); ++i) {
      model.particles.x.col(i) = F * model.particles.rest_x.col(i);
      model.particles.q[i] = Quaterniond(turn);
    }
    for (int g = 0; g < model.groups.size(); ++g) {
      Vector3d centre;
      extract_rotation(group_moment_matrix(model.groups, g, model.particles, centre),
                       model.groups.rotation[g], 100);
    }
    GroupFailure out;
    evaluate_group_failure(model, out);
    ASSERT_EQ(out.index.cols(), model.groups.size());
    // The co-rotated strain uses the rotation of the group's moment matrix A = F M (shape
    // matching's), M = sum m r r^T. Where M commutes with the strain (an interior group, M
    // diagonal in the lattice's fibre axes) that rotation is turn and the strain is exact, up to
    // the extraction's convergence and rounding: 1e-9 of the strength. Elsewhere it differs from
    // turn by O(eps), so the strain is off by O(eps^2): the stress by at most eps_max |sigma|, a
    // quadratic index by twice that.
    const double eps_max = e.cwiseAbs().maxCoeff();
    int interior = 0;
    for (int g = 0; g < model.groups.size(); ++g) {
      const bool full = model.groups.offsets[g + 1] - model.groups.offsets[g] == 19;
      interior += full;
      const double tol = full ? 1e-9 : eps_max;
      EXPECT_LE((out.stress.col(g) - sigma).norm(), tol * std::abs(c.stress)) << g;
      for (int m = 0; m < kFailureModes; ++m)
        EXPECT_NEAR(out.index(m, g), m == c.mode ? 1.0 : 0.0, 2 * tol) << kFailureModeNames[m] << g;
      EXPECT_EQ(out.critical_mode[static_cast<std::size_t>(g)], c.mode) << g;
    }
    EXPECT_GT(interior, 0);
  }
}

}  // namespace
}  // namespace pbdwood
