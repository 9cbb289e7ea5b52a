// Rotation invariance (objectivity of the discretised problem): a cantilever whose geometry,
// supports, loads and grain are all rotated by a proper rotation Q must give the rotated
// response, u' = Q u and r' = Q r for every handle and sigma' = Q sigma Q^T for the volume-mean
// stress, to solver tolerance. With the box geometry (spanning the origin to `size`) the rotation
// is the cyclic axis permutation (x, y, z) -> (y, z, x), det Q = +1, which maps the box and its
// structured mesh onto themselves up to relabelling; the partition, the DoF numbering and the
// AMG hierarchy all differ, so agreement is not a tautology. Grain and load are oblique to every
// axis so that every component of the response is non-zero.
#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

#include <array>
#include <iostream>
#include <string>

#include "fem_reference/orthotropic_problem.hpp"
#include "fem_test_scenes.hpp"
#include "fem_test_solve.hpp"

using namespace fem_reference;
using fem_test::box;

namespace {

bool root() { return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0; }

wood::Scene oblique_cantilever() {
  wood::Scene s = fem_test::box_scene("oblique-cantilever", {0.5, 0.05, 0.05});
  s.fibers = fem_test::fibers({1, 0.2, 0.1}, {0, 1, 0.3});
  s.supports.push_back(fem_test::clamp("root", box({-1, -1, -1}, {0.01, 1, 1})));
  s.loads.push_back(fem_test::force("tip", box({0.475, -1, -1}, {1, 1, 1}), {10, 20, -50}));
  s.gravity = {0, 0, -9.81};
  return s;
}

/// Applies the permutation matrix P (a proper rotation mapping [0, size] onto [0, P size]).
wood::Scene rotated(const wood::Scene& s, const Eigen::Matrix3d& P) {
  wood::Scene r = s;
  r.name = s.name + "-rotated";
  r.file = r.name + " (built in code)";
  r.geometry.size = P * s.geometry.size;
  const auto map_box = [&](const wood::Box& b) {
    // A permutation keeps lo <= hi componentwise.
    return box(P * b.lo, P * b.hi);
  };
  for (auto& sup : r.supports) sup.box = map_box(sup.box);
  for (auto& l : r.loads) {
    l.box = map_box(l.box);
    l.value = P * l.value;
  }
  r.fibers.L = P * s.fibers.L;
  r.fibers.R = P * s.fibers.R;
  r.fibers.T = P * s.fibers.T;
  r.gravity = P * s.gravity;
  return r;
}

using fem_test::Response;

Response solve(const wood::Scene& scene, std::array<unsigned int, 3> cells) {
  ProblemSettings s;
  s.degree = 2;
  s.cells = cells;
  s.load_steps = 1;
  return fem_test::elastic_response(scene, s);
}

}  // namespace

// Mesh 20 x 2 x 2 Q2 (rotated: 2 x 2 x 20). Tolerance: CG stops at ||b - A x|| <= 1e-12 ||b||;
// the two discrete solutions then differ by solver error alone, measured 1.2e-11 relative (the
// figure is printed). The bound 1e-8 keeps a margin of ~1000 over that, while a wrong rotation of
// any input (the grain alone, checked below, or one load component) changes the answer by order
// one.
TEST(RotationInvariance, CyclicPermutationRotatesTheResponse) {
  Eigen::Matrix3d P;
  P << 0, 1, 0, 0, 0, 1, 1, 0, 0;  // (x, y, z) -> (y, z, x)
  ASSERT_NEAR(P.determinant(), 1.0, 1e-15);
  const wood::Scene a = oblique_cantilever();
  const wood::Scene b = rotated(a, P);
  const Response ra = solve(a, {{20, 2, 2}});
  const Response rb = solve(b, {{2, 2, 20}});
  double worst = 0;
  for (const std::string name : {"root", "tip"}) {
    const auto& ha = ra.run.handle(name);
    const auto& hb = rb.run.handle(name);
    const Eigen::Vector3d ua = P * ha.displacement_m.back(), ub = hb.displacement_m.back();
    const Eigen::Vector3d fa = P * ha.reaction_force_N.back(), fb = hb.reaction_force_N.back();
    if (name == "tip") {
      EXPECT_LT((ua - ub).norm(), 1e-8 * ua.norm()) << name;
      worst = std::max(worst, (ua - ub).norm() / ua.norm());
      // Every component of the response is non-zero (the test would miss a permuted component
      // otherwise).
      EXPECT_GT(ua.cwiseAbs().minCoeff(), 1e-3 * ua.norm());
    }
    EXPECT_LT((fa - fb).norm(), 1e-8 * fa.norm()) << name;
    worst = std::max(worst, (fa - fb).norm() / fa.norm());
  }
  Eigen::Matrix3d sa, sb;
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j) {
      sa(i, j) = ra.stats.mean_stress[i][j];
      sb(i, j) = rb.stats.mean_stress[i][j];
    }
  const Eigen::Matrix3d sa_rotated = P * sa * P.transpose();
  EXPECT_LT((sa_rotated - sb).norm(), 1e-8 * sa.norm());
  worst = std::max(worst, (sa_rotated - sb).norm() / sa.norm());
  // A rotation of the geometry alone (grain left as it was) is not a symmetry: the response must
  // change by far more than the tolerance, or the comparison above proves nothing.
  wood::Scene c = b;
  c.fibers = a.fibers;
  const Response rc = solve(c, {{2, 2, 20}});
  const Eigen::Vector3d ua = P * ra.run.handle("tip").displacement_m.back();
  EXPECT_GT((ua - rc.run.handle("tip").displacement_m.back()).norm(), 1e-2 * ua.norm());
  if (root())
    std::cout << "  cyclic permutation: largest relative difference " << worst << " (tip u, "
              << "reactions, mean stress); " << ra.run.linear_iterations << " vs "
              << rb.run.linear_iterations << " CG its\n";
}
