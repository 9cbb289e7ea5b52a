// The batched (SIMD across constraints of one colour) kernels against the scalar kernels they
// restate: the same formulas in the same order per constraint, so the two may differ by FMA
// contraction and rounding only.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "pbdwood/build/lattice_builder.hpp"
#include "pbdwood/constraints/cosserat.hpp"
#include "pbdwood/constraints/shape_matching.hpp"
#include "pbdwood/model/quaternion.hpp"
#include "scene_fixtures.hpp"

namespace pbdwood {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

/// A jittered 8 x 4 x 4 lattice of spruce, clamped at x <= 0.01 (two layers of kinematic
/// particles, so groups near the clamp mix kinematic and free members), displaced by up to 10 %
/// of the spacing and with orientations turned by up to 0.05 rad at random: every goal is
/// violated and every group has a different rotation.
Model deformed_lattice() {
  const wood::Scene scene = test::beam_scene(
      "[0.08, 0.04, 0.04]",
      R"("supports": [{"name": "root", "type": "clamp", "box": [[-1, -1, -1], [0.01, 1, 1]]}],
         "end_time_s": 1)");
  Numerics n;
  n.spacing_m = 0.01;
  n.jitter = 0.2;
  Model m = build_lattice_model(scene, n);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Particles& p = m.particles;
  for (int i = 0; i < p.size(); ++i) {
    if (p.inv_mass[i] == 0.0) continue;
    p.x.col(i) += 1e-3 * Vector3d(u(rng), u(rng), u(rng));
    rotate_by(p.q[i], 0.05 * Vector3d(u(rng), u(rng), u(rng)));
  }
  return m;
}

/// max |a - b| / max |a - ref| over the columns: the difference of the two kernels relative to
/// the change the projection made (so that 1e-12 is a statement about the corrections, not
/// about the positions' magnitude).
double relative_difference(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b,
                           const Eigen::Matrix3Xd& ref) {
  const double change = (a - ref).cwiseAbs().maxCoeff();
  EXPECT_GT(change, 0.0);
  return (a - b).cwiseAbs().maxCoeff() / change;
}

Eigen::Matrix3Xd quaternion_vectors(const std::vector<Quaterniond>& q) {
  Eigen::Matrix3Xd v(3, static_cast<Eigen::Index>(q.size()));
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Quaterniond d = q[i].w() < 0 ? Quaterniond(-q[i].coeffs()) : q[i];  // q ~ -q
    v.col(static_cast<Eigen::Index>(i)) = d.vec();
  }
  return v;
}

// Two iterations (the first zeroes the multipliers, the second starts from them) of every colour,
// scalar group by group against batches. The batches of each colour run through the counts
// 4, 3, 2, 1 in turn, so partial batches (a colour's tail, padded with repeated lanes that write
// nothing) are exercised whatever the colour sizes; any partition of a colour is valid since its
// groups share no particle. Groups of a batch differ in size (boundary groups have fewer than 19
// members), so the zero-mass dummy members are exercised too.
//
// Tolerance 1e-12 relative to the change: the two evaluate the same expressions with different
// contraction into FMAs and a reciprocal in place of a division in the normalisations; each
// differs by a few ulps, i.e. ~1e-16 of the values, and the positions carry ~1e-2 m against
// corrections of ~1e-4 m, so the expected difference is ~1e-16 x 1e2 x (error growth over two
// rotation-extraction sweeps and two iterations, O(10)) ~ 1e-13 of the correction.
TEST(ShapeMatchingBatch, EqualsTheScalarKernelOnADeformedJitteredLattice) {
  Model scalar = deformed_lattice();
  Model batched = scalar;
  const Model start = scalar;
  const ShapeMatchingGroups& G = scalar.groups;

  // The fixture exercises what it claims: groups of several sizes, and groups mixing kinematic
  // and free members.
  int mixed = 0, smallest = kMaxGroupMembers, largest = 0;
  for (int g = 0; g < G.size(); ++g) {
    int kinematic = 0;
    const int size = G.offsets[g + 1] - G.offsets[g];
    for (int k = G.offsets[g]; k < G.offsets[g + 1]; ++k)
      kinematic += scalar.particles.inv_mass[G.members[k]] == 0.0;
    mixed += kinematic > 0 && kinematic < size;
    smallest = std::min(smallest, size);
    largest = std::max(largest, size);
  }
  EXPECT_GT(mixed, 4);
  EXPECT_EQ(largest, 19);
  EXPECT_LT(smallest, largest);

  const double dt = 1e-4;
  const int rotation_iterations = 2;
  int batches_of[kGroupBatch + 1] = {};
  for (int it = 0; it < 2; ++it) {
    for (std::size_t c = 0; c + 1 < G.colour_offsets.size(); ++c) {
      const int first = G.colour_offsets[c], last = G.colour_offsets[c + 1];
      for (int g = first; g < last; ++g)
        project_shape_matching_group(scalar.groups, g, scalar.particles, dt, rotation_iterations,
                                     it == 0);
      int want = kGroupBatch;
      for (int g = first; g < last;) {
        const int count = std::min(want, last - g);
        project_shape_matching_batch(batched.groups, g, count, batched.particles, dt,
                                     rotation_iterations, it == 0);
        ++batches_of[count];
        g += count;
        want = want == 1 ? kGroupBatch : want - 1;
      }
    }
  }
  for (int count = 1; count <= kGroupBatch; ++count) EXPECT_GT(batches_of[count], 0) << count;

  const Particles &a = scalar.particles, &b = batched.particles;
  const Eigen::Matrix3Xd zero = Eigen::Matrix3Xd::Zero(3, G.member_count());
  const double dx = relative_difference(a.x, b.x, start.particles.x);
  const double dq = relative_difference(quaternion_vectors(a.q), quaternion_vectors(b.q),
                                        quaternion_vectors(start.particles.q));
  const double drot = relative_difference(quaternion_vectors(scalar.groups.rotation),
                                          quaternion_vectors(batched.groups.rotation),
                                          quaternion_vectors(start.groups.rotation));
  const double dlx = relative_difference(scalar.groups.lambda_x, batched.groups.lambda_x, zero);
  const double dlq = relative_difference(scalar.groups.lambda_q, batched.groups.lambda_q, zero);
  std::cout << "[ figure ] batched - scalar, relative to the change: x " << dx << ", q " << dq
            << ", group rotations " << drot << ", lambda_x " << dlx << ", lambda_q " << dlq << "\n";
  EXPECT_LT(dx, 1e-12);
  EXPECT_LT(dq, 1e-12);
  EXPECT_LT(drot, 1e-12);
  EXPECT_LT(dlx, 1e-12);
  EXPECT_LT(dlq, 1e-12);
  // Kinematic particles are not moved by either kernel.
  for (int i = 0; i < b.size(); ++i) {
    if (b.inv_mass[i] == 0.0) {
      EXPECT_EQ((b.x.col(i) - start.particles.x.col(i)).norm(), 0.0);
    }
  }
}

// The Gauss-Seidel rod kernels: every stretch-shear colour, then every bend-twist colour, twice
// (the second sweep starts from non-zero multipliers), scalar constraint by constraint against
// batches whose counts cycle through 4, 3, 2, 1 (partial batches whatever the colour sizes).
// The clamp fixes the first edges (inverse inertia 0) and particles (inverse mass 0), so the
// masked updates are exercised. Tolerance as above: the same expressions, FMA contraction and
// rounding apart, relative to the change the sweeps made.
TEST(RodBatch, EqualsTheScalarGaussSeidelKernels) {
  Model scalar = deformed_lattice();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  RodEdges& edges = scalar.rods.edges;
  for (int e = 0; e < edges.size(); ++e) {
    edges.inv_inertia[e] = edges.fixed[e] ? 0.0 : 1.0 / edges.inertia[e];
    if (!edges.fixed[e]) rotate_by(edges.q[e], 0.05 * Vector3d(u(rng), u(rng), u(rng)));
  }
  int fixed = 0;
  for (int e = 0; e < edges.size(); ++e) fixed += edges.fixed[e];
  EXPECT_GT(fixed, 0);
  Model batched = scalar;
  const Model start = scalar;

  const double dt = 1e-4;
  int batches_of[kRodBatch + 1] = {};
  auto batched_sweep = [&](const std::vector<int>& colours, auto&& project) {
    for (std::size_t c = 0; c + 1 < colours.size(); ++c) {
      int want = kRodBatch;
      for (int k = colours[c]; k < colours[c + 1];) {
        const int count = std::min(want, colours[c + 1] - k);
        project(k, count);
        ++batches_of[count];
        k += count;
        want = want == 1 ? kRodBatch : want - 1;
      }
    }
  };
  for (int it = 0; it < 2; ++it) {
    RodSet& r = scalar.rods;
    Particles& p = scalar.particles;
    for (std::size_t k = 0; k < r.stretch_shear.size(); ++k) {
      const StretchShearConstraint& s = r.stretch_shear[k];
      project_stretch_shear(p.x.col(s.p0), p.x.col(s.p1), p.inv_mass[s.p0], p.inv_mass[s.p1],
                            r.edges.q[s.edge], r.edges.inv_inertia[s.edge], s.rest_length,
                            s.compliance, dt, r.lambda_ss.col(static_cast<Eigen::Index>(k)));
    }
    for (std::size_t k = 0; k < r.bend_twist.size(); ++k) {
      const BendTwistConstraint& b = r.bend_twist[k];
      project_bend_twist(r.edges.q[b.e0], r.edges.inv_inertia[b.e0], r.edges.q[b.e1],
                         r.edges.inv_inertia[b.e1], b.rest_darboux, b.compliance, dt,
                         r.lambda_bt.col(static_cast<Eigen::Index>(k)));
    }
    RodSet& rb = batched.rods;
    batched_sweep(rb.ss_colours, [&](int k, int count) {
      project_stretch_shear_batch(rb, batched.particles, k, count, dt);
    });
    batched_sweep(rb.bt_colours,
                  [&](int k, int count) { project_bend_twist_batch(rb, k, count, dt); });
  }
  for (int count = 1; count <= kRodBatch; ++count) EXPECT_GT(batches_of[count], 0) << count;

  const Eigen::Matrix3Xd zero_ss = Eigen::Matrix3Xd::Zero(3, scalar.rods.lambda_ss.cols());
  const Eigen::Matrix3Xd zero_bt = Eigen::Matrix3Xd::Zero(3, scalar.rods.lambda_bt.cols());
  const double dx = relative_difference(scalar.particles.x, batched.particles.x, start.particles.x);
  const double dq = relative_difference(quaternion_vectors(scalar.rods.edges.q),
                                        quaternion_vectors(batched.rods.edges.q),
                                        quaternion_vectors(start.rods.edges.q));
  const double dss = relative_difference(scalar.rods.lambda_ss, batched.rods.lambda_ss, zero_ss);
  const double dbt = relative_difference(scalar.rods.lambda_bt, batched.rods.lambda_bt, zero_bt);
  std::cout << "[ figure ] batched - scalar, relative to the change: x " << dx << ", edge q " << dq
            << ", lambda_ss " << dss << ", lambda_bt " << dbt << "\n";
  EXPECT_LT(dx, 1e-12);
  EXPECT_LT(dq, 1e-12);
  EXPECT_LT(dss, 1e-12);
  EXPECT_LT(dbt, 1e-12);
  for (int e = 0; e < edges.size(); ++e) {
    if (edges.fixed[e]) {
      EXPECT_EQ(batched.rods.edges.q[e].coeffs(), start.rods.edges.q[e].coeffs());
    }
  }
}

// The orientation coupling kernel, likewise: every colour twice, scalar against batches of
// cycling counts; clamped particles and fixed edges (inverse inertia 0) are among them.
TEST(CouplingBatch, EqualsTheScalarKernel) {
  Model scalar = deformed_lattice();
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  RodEdges& edges = scalar.rods.edges;
  for (int e = 0; e < edges.size(); ++e) {
    edges.inv_inertia[e] = edges.fixed[e] ? 0.0 : 1.0 / edges.inertia[e];
    if (!edges.fixed[e]) rotate_by(edges.q[e], 0.05 * Vector3d(u(rng), u(rng), u(rng)));
  }
  Model batched = scalar;
  const Model start = scalar;
  const double dt = 1e-4;
  int batches_of[kRodBatch + 1] = {};
  for (int it = 0; it < 2; ++it) {
    RodSet& r = scalar.rods;
    Particles& p = scalar.particles;
    for (std::size_t k = 0; k < r.coupling.size(); ++k) {
      const CouplingConstraint& c = r.coupling[k];
      project_orientation_coupling(p.q[c.particle], p.inv_inertia[c.particle], r.edges.q[c.edge],
                                   r.edges.inv_inertia[c.edge], c.rest_relative, c.compliance, dt,
                                   r.lambda_c.col(static_cast<Eigen::Index>(k)));
    }
    RodSet& rb = batched.rods;
    for (std::size_t c = 0; c + 1 < rb.c_colours.size(); ++c) {
      int want = kRodBatch;
      for (int k = rb.c_colours[c]; k < rb.c_colours[c + 1];) {
        const int count = std::min(want, rb.c_colours[c + 1] - k);
        project_orientation_coupling_batch(rb, batched.particles, k, count, dt);
        ++batches_of[count];
        k += count;
        want = want == 1 ? kRodBatch : want - 1;
      }
    }
  }
  for (int count = 1; count <= kRodBatch; ++count) EXPECT_GT(batches_of[count], 0) << count;
  const Eigen::Matrix3Xd zero = Eigen::Matrix3Xd::Zero(3, scalar.rods.lambda_c.cols());
  const double dqp = relative_difference(quaternion_vectors(scalar.particles.q),
                                         quaternion_vectors(batched.particles.q),
                                         quaternion_vectors(start.particles.q));
  const double dqe = relative_difference(quaternion_vectors(scalar.rods.edges.q),
                                         quaternion_vectors(batched.rods.edges.q),
                                         quaternion_vectors(start.rods.edges.q));
  const double dl = relative_difference(scalar.rods.lambda_c, batched.rods.lambda_c, zero);
  std::cout << "[ figure ] batched - scalar, relative to the change: particle q " << dqp
            << ", edge q " << dqe << ", lambda_c " << dl << "\n";
  EXPECT_LT(dqp, 1e-12);
  EXPECT_LT(dqe, 1e-12);
  EXPECT_LT(dl, 1e-12);
  for (int i = 0; i < batched.particles.size(); ++i) {
    if (batched.particles.inv_inertia[i] == 0.0) {
      EXPECT_EQ(batched.particles.q[i].coeffs(), start.particles.q[i].coeffs());
    }
  }
}

}  // namespace
}  // namespace pbdwood
