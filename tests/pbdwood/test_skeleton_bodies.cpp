// Branches, forks and trees from a skeleton (wood/skeleton.hpp): the generated surface, the grain
// the sampling follows through bends and forks, and the bodies under gravity and a sideways pull.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <iostream>

#include "pbdwood/mesh/gmsh_surface.hpp"
#include "pbdwood/mesh/sampled_model.hpp"
#include "pbdwood/mesh/surface_mesh.hpp"
#include "pbdwood/solver/solver.hpp"

using namespace pbdwood;

namespace {

wood::Scene scene(const std::string& name) {
  return wood::load_scene(std::string(PBDWOOD_SCENES_DIR) + "/" + name + ".json");
}

/// The largest angle [rad] between a rod edge whose midpoint satisfies `where` and `direction`.
template <class Where>
double worst_edge_angle(const Model& m, const Eigen::Vector3d& direction, Where where) {
  double worst = 0;
  int edges = 0;
  for (const StretchShearConstraint& c : m.rods.stretch_shear) {
    const Eigen::Vector3d a = m.particles.rest_x.col(c.p0), b = m.particles.rest_x.col(c.p1);
    if (!where(0.5 * (a + b))) continue;
    worst =
        std::max(worst, std::acos(std::min(1.0, std::abs((b - a).normalized().dot(direction)))));
    ++edges;
  }
  EXPECT_GT(edges, 20);
  return worst;
}

}  // namespace

TEST(SkeletonSurface, OneSegmentIsAClosedFrustumOfItsVolume) {
  // The polyhedron inscribed in the cone loses (1 - cos(pi/n)) of the area per facet ring, and
  // gmsh's triangles of edge r/10 put n above 60: under 0.2 %; 1 % allowed.
  const wood::SkeletonSegment s{{0, 0, 0}, {0, 0.1, 0.3}, 0.03, 0.02};
  const GmshTriangles t = skeleton_triangles({s}, 0.002, "test");
  SurfaceMesh m{t.vertices, t.triangles, t.groups};
  orient_outward(m);
  ASSERT_NO_THROW(check_closed_surface(m, "frustum"));
  const double h = (s.to - s.from).norm();
  const double exact =
      M_PI * h / 3 *
      (s.radius_from * s.radius_from + s.radius_from * s.radius_to + s.radius_to * s.radius_to);
  const SolidRegion solid(m);
  std::cout << "  frustum: " << t.triangles.cols() << " triangles, volume " << solid.volume()
            << " m^3 against " << exact << "\n";
  EXPECT_NEAR(solid.volume() / exact, 1.0, 0.01);
  EXPECT_TRUE(solid.inside({0, 0.05, 0.15}));
  EXPECT_FALSE(solid.inside({0.03, 0.05, 0.15}));
}

TEST(SkeletonSurface, MeshingLeavesOpenMPsThreadCountAsItFoundIt) {
  // gmsh sets the process's OpenMP thread count from its own option (1 by default); the solver
  // and the fracture mesh that run after the surface is made must keep theirs.
  const int before = omp_get_max_threads();
  const int wanted = before + 1;
  omp_set_num_threads(wanted);
  skeleton_triangles({{{0, 0, 0}, {0, 0, 0.1}, 0.02, 0.02}}, 0.005, "test");
  EXPECT_EQ(omp_get_max_threads(), wanted);
  omp_set_num_threads(before);
}

TEST(SkeletonSurface, SegmentsThatDoNotTouchAreRefused) {
  const std::vector<wood::SkeletonSegment> apart = {{{0, 0, 0}, {0, 0, 0.2}, 0.02, 0.02},
                                                    {{0.5, 0, 0}, {0.5, 0, 0.2}, 0.02, 0.02}};
  try {
    skeleton_triangles(apart, 0.005, "scene.json: geometry.segments");
    FAIL() << "two separate solids were accepted";
  } catch (const wood::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("geometry.segments: the segments make 2 separate solids"),
              std::string::npos)
        << e.what();
  }
}

TEST(SkeletonGrain, RodsFollowTheCentrelineThroughTheFork) {
  // scenes/branch-fork.json: a trunk up z to the joint at z = 0.5 m and two limbs. Away from the
  // joint (more than two radii) the grain is a segment's tangent, and the rods follow it to the
  // midpoint rule's accuracy on a straight field: exactly, up to rounding.
  const wood::Scene s = scene("branch-fork");
  SamplingStatistics stats;
  const Model m = build_sampled_model(s, resolve_numerics(s), &stats);
  std::cout << "  fork: " << stats.particles << " particles, " << stats.rods
            << " rods, rod edges against the grain: mean " << stats.mean_edge_angle_rad
            << " rad, worst " << stats.max_edge_angle_rad << " rad\n";
  // Across the joint the grain turns over about a radius; an edge one spacing long there meets
  // it within a few hundredths of a radian.
  EXPECT_LT(stats.mean_edge_angle_rad, 1e-3);
  EXPECT_LT(stats.max_edge_angle_rad, 0.05);
  const auto& seg = s.geometry.skeleton;
  const Eigen::Vector3d trunk = (seg[0].to - seg[0].from).normalized();
  const Eigen::Vector3d limb = (seg[1].to - seg[1].from).normalized();
  // Below z = 0.35 m the limbs' weight in the blend is below exp(-(0.15 / 0.016)^2) ~ 1e-38.
  EXPECT_LT(worst_edge_angle(m, trunk, [](const Eigen::Vector3d& x) { return x.z() < 0.35; }),
            1e-9);
  EXPECT_LT(worst_edge_angle(m, limb,
                             [&](const Eigen::Vector3d& x) {
                               const double t = (x - seg[1].from).dot(limb);
                               return t > 0.1 && (x - seg[1].from - t * limb).norm() < 0.015;
                             }),
            1e-9);
}

TEST(SkeletonGrain, RodsFollowTheBendOfTheCurvedBranch) {
  // scenes/branch-curved.json: six segments along an eighth of a circle of radius 0.6 m, turning
  // 7.5 degrees at each joint, which the blend smooths over about a radius: the grain bends with
  // the branch. The rods follow the grain, and a rod running from the base to the tip turns as
  // the centreline does between its first and last segments, by 5 x 7.5 degrees (within 0.02
  // rad: the rod's end edges lie in the end segments, a radius off the axis).
  const wood::Scene s = scene("branch-curved");
  SamplingStatistics stats;
  const Model m = build_sampled_model(s, resolve_numerics(s), &stats);
  std::cout << "  curved branch: " << stats.particles << " particles, rod edges against the "
            << "grain: mean " << stats.mean_edge_angle_rad << " rad\n";
  EXPECT_LT(stats.mean_edge_angle_rad, 1e-3);
  const Rod* longest = &m.rods.rods.front();
  for (const Rod& r : m.rods.rods)
    if (r.count > longest->count) longest = &r;
  auto at = [&](int k) { return m.particles.rest_x.col(m.rods.chain[longest->first + k]); };
  const Eigen::Vector3d first = (at(1) - at(0)).normalized();
  const Eigen::Vector3d last = (at(longest->count - 1) - at(longest->count - 2)).normalized();
  const double turn = std::acos(std::min(1.0, first.dot(last)));
  std::cout << "  its longest rod: " << longest->count << " particles, turning " << turn
            << " rad\n";
  const auto& seg = s.geometry.skeleton;
  const double centreline = std::acos((seg.front().to - seg.front().from)
                                          .normalized()
                                          .dot((seg.back().to - seg.back().from).normalized()));
  EXPECT_NEAR(turn, centreline, 0.02);
}

namespace {

/// Runs the scene to its end on its numerics and checks what a stable body under dead loads at
/// rest must show: no blow-up (the solver throws BlowUpError), every step converged, the
/// sideways pull moving its handle along it, and Clapeyron's theorem, elastic energy = 1/2 the
/// work the final loads do over the final displacements (gravity included), within 5 % (the
/// rest tolerance and geometric nonlinearity at these deflections are far below it).
void pull_and_sag(const std::string& name) {
  const wood::Scene s = scene(name);
  const Numerics n = resolve_numerics(s);
  Model m = build_sampled_model(s, n);
  Solver solver(m, n);
  ASSERT_NO_THROW(while (solver.time() < s.end_time_s - 0.5 * n.dt_s) solver.step());
  EXPECT_EQ(solver.convergence().unconverged_steps, 0);
  EXPECT_TRUE(solver.at_rest());
  int tip = -1;
  for (std::size_t k = 0; k < m.handles.size(); ++k)
    if (m.handles[k].name == "tip") tip = static_cast<int>(k);
  ASSERT_GE(tip, 0);
  const Eigen::Vector3d pull = s.loads[0].value;
  const Eigen::Vector3d u_tip = solver.handle_state(tip).displacement;
  EXPECT_GT(u_tip.dot(pull), 0.0);
  double work = pull.dot(u_tip);
  for (int i = 0; i < m.particles.size(); ++i)
    work += m.particles.mass[i] * s.gravity.dot(m.particles.x.col(i) - m.particles.rest_x.col(i));
  const double elastic = solver.energies().elastic;
  std::cout << "  " << name << ": " << m.particles.size() << " particles, tip moved "
            << u_tip.transpose() << " m; elastic energy " << elastic << " J, half the loads' work "
            << 0.5 * work << " J\n";
  EXPECT_NEAR(elastic, 0.5 * work, 0.05 * 0.5 * work);
}

}  // namespace

TEST(SkeletonBodies, CurvedBranchSagsAndBendsUnderAPullWithoutBlowingUp) {
  pull_and_sag("branch-curved");
}
TEST(SkeletonBodies, ForkSagsAndBendsUnderAPullWithoutBlowingUp) { pull_and_sag("branch-fork"); }
TEST(SkeletonBodies, TreeSagsAndBendsUnderAPullWithoutBlowingUp) { pull_and_sag("tree-small"); }
