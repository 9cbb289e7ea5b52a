// The cut fracture makes through a group (pbdwood/solver/fracture_cut.hpp): the links it removes
// and the fragments it leaves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/solver/fracture_cut.hpp"
#include "pbdwood/solver/solver.hpp"

namespace pbdwood {
namespace {

using Eigen::Vector3d;

/// A spruce bar 100 x 20 x 20 mm at 5 mm spacing, fibres along x, clamped at x = 0, built for
/// the global solver.
struct Bar {
  Model model;
  Numerics numerics;
  Bar() {
    const wood::Scene scene = wood::parse_scene(
        R"({"name": "bar", "geometry": {"type": "box", "size": [0.1, 0.02, 0.02]},
            "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
            "material": {"preset": "sitka-spruce"},
            "supports": [{"name": "grip", "type": "clamp", "box": [[-1, -1, -1], [0.006, 1, 1]]}],
            "gravity": [0, 0, 0], "end_time_s": 0.01, "pbd": {"spacing_m": 0.005}})",
        "bar.json");
    numerics = resolve_numerics(scene);
    model = build_lattice_model(scene, numerics);
  }
  /// The group built around the particle nearest `at`.
  int group_near(const Vector3d& at) const {
    int best = 0;
    for (int g = 1; g < model.groups.size(); ++g)
      if ((model.particles.rest_x.col(model.groups.centre[g]) - at).norm() <
          (model.particles.rest_x.col(model.groups.centre[best]) - at).norm())
        best = g;
    return best;
  }
};

TEST(FractureCut, TheLinksAcrossAGroupsPlaneAreThoseOfItsMembersOnEitherSide) {
  Bar bar;
  const Model& m = bar.model;
  const FractureIndex index(m);
  const int g = bar.group_near({0.0475, 0.0075, 0.0075});
  const Vector3d point = m.particles.rest_x.col(m.groups.centre[g]);
  const Vector3d n = Vector3d::UnitX();
  const auto above = [&](int i) { return n.dot(m.particles.rest_x.col(i) - point) >= 0; };
  const LinksAcross links = links_across(m, index, g, point, n);
  ASSERT_FALSE(links.groups.empty());
  EXPECT_NE(std::find(links.groups.begin(), links.groups.end(), g), links.groups.end());
  std::vector<int> members(m.groups.members.begin() + m.groups.begin(g),
                           m.groups.members.begin() + m.groups.end(g));
  for (std::size_t k = 0; k < links.groups.size(); ++k) {
    const int h = links.groups[k];
    // Each far member is one of g's, on the other side from h's particle, and a member of h.
    for (int i : links.far_members[k]) {
      EXPECT_NE(std::find(members.begin(), members.end(), i), members.end());
      EXPECT_NE(above(i), above(m.groups.centre[h]));
      EXPECT_NE(std::find(m.groups.members.begin() + m.groups.begin(h),
                          m.groups.members.begin() + m.groups.end(h), i),
                m.groups.members.begin() + m.groups.end(h));
    }
  }
  // The rod segments across: along x, between g's members on both sides of x = x_g.
  ASSERT_FALSE(links.segments.empty());
  for (int s : links.segments) {
    const StretchShearConstraint& c = m.rods.stretch_shear[s];
    EXPECT_NE(above(c.p0), above(c.p1));
  }
  // Cut, nothing of g is left across the plane.
  Model cut_model = m;
  Solver solver(cut_model, bar.numerics);
  const CutCount count = cut_group(solver, index, g, point, n);
  std::size_t far = 0;
  for (const std::vector<int>& f : links.far_members) far += f.size();
  EXPECT_EQ(count.members, static_cast<int>(far));
  EXPECT_EQ(count.edges, static_cast<int>(links.segments.size()));
  EXPECT_TRUE(links_across(cut_model, index, g, point, n).groups.empty());
}

TEST(FractureCut, CuttingEveryGroupOfALayerSeparatesTheBarInTwo) {
  Bar bar;
  Model& m = bar.model;
  EXPECT_EQ(count_fragments(m), 1);
  const FractureIndex index(m);
  Solver solver(m, bar.numerics);
  // The groups built around the layer x = 47.5 mm, each cut across its own plane x = 47.5 mm:
  // the links between the layers at 42.5 mm and 47.5 mm go.
  for (int g = 0; g < m.groups.size(); ++g) {
    const Vector3d X = m.particles.rest_x.col(m.groups.centre[g]);
    if (std::abs(X.x() - 0.0475) < 1e-9) cut_group(solver, index, g, X, Vector3d::UnitX());
  }
  EXPECT_EQ(count_fragments(m), 2);
}

}  // namespace
}  // namespace pbdwood
