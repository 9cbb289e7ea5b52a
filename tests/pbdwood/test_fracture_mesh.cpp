// The Voronoi fracture mesh (pbdwood/mesh/voronoi_fracture_mesh.hpp) and its skinning
// (pbdwood/solver/skinning.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "mesh_fixtures.hpp"
#include "pbdwood/mesh/cell_clipping.hpp"
#include "pbdwood/mesh/fibre_sampling.hpp"
#include "pbdwood/mesh/gmsh_surface.hpp"
#include "pbdwood/mesh/patch_clipping.hpp"
#include "pbdwood/mesh/sampled_model.hpp"
#include "pbdwood/mesh/voronoi_cells.hpp"
#include "pbdwood/mesh/voronoi_fracture_mesh.hpp"
#include "pbdwood/model/topology.hpp"
#include "pbdwood/solver/skinning.hpp"
#include "scene_fixtures.hpp"

using namespace pbdwood;

namespace {

constexpr double kSpacing = 0.01;  // [m]
constexpr double kEps = std::numeric_limits<double>::epsilon();

/// The cells partition the solid (a Voronoi diagram clipped to it), but voro++ computes each cell
/// on its own and places its vertices within 1e-11 of their planes in its units, the reach (the
/// tolerance of its config.hh): two cells' copies of a face may leave a gap or overlap 2e-11
/// reaches thin. Over the interior faces, about 3 V / h of area at spacing h, and with a reach of
/// at most 3.5 h (a lattice's two cell diagonals), the volumes sum to the solid's within
/// 3 x 2e-11 x 3.5 = 2.1e-10 relative; the clipping's own rounding is far smaller.
constexpr double kFillTolerance = 2.1e-10;

struct Case {
  const char* name;
  SurfaceMesh surface;
  double spacing;
};

std::vector<Case> solids() {
  return {{"box", test::box_surface({0.2, 0.04, 0.04}), kSpacing},
          {"64-sided cylinder", test::cylinder_surface(0.03, 0.15, 64), kSpacing},
          {"fork", test::fork_surface(), 0.008}};
}

}  // namespace

TEST(FractureMesh, EveryCellIsClosedOutwardAndTheCellsFillTheSolid) {
  for (const Case& c : solids()) {
    SCOPED_TRACE(c.name);
    const SolidRegion solid(c.surface);
    const FibreSampling s = sample_fibres(solid, wood::FiberField{}, c.spacing, 5);
    const double reach = FibreSamplingRule::reach * c.spacing;
    const FractureMesh mesh = voronoi_fracture_mesh(s.positions, c.surface, reach);
    ASSERT_EQ(mesh.cells(), s.positions.cols());
    double sum = 0;
    int clipped = 0;
    for (int i = 0; i < mesh.cells(); ++i) {
      const CellCheck check = check_cell(mesh, i);
      EXPECT_TRUE(check.closed) << "cell " << i;
      // Outward: positive enclosed volume, the one the builder reports (CGAL's PMP::volume of
      // the same triangles for clipped cells, voro++'s for whole ones), to rounding.
      EXPECT_GT(check.volume, 0.0) << "cell " << i;
      EXPECT_NEAR(check.volume, mesh.volume[i], 1e-9 * mesh.volume[i]) << "cell " << i;
      for (int t = mesh.triangle_offsets[i]; t < mesh.triangle_offsets[i + 1]; ++t)
        EXPECT_EQ(mesh.triangle_cell[t], i);
      sum += mesh.volume[i];
      clipped += mesh.clipped[i];
    }
    std::cout << "  " << c.name << ": " << mesh.cells() << " cells, " << clipped
              << " clipped: volume " << sum << " of " << solid.volume() << " m^3 ("
              << sum / solid.volume() - 1 << " relative)\n";
    EXPECT_NEAR(sum / solid.volume(), 1.0, kFillTolerance);
  }
}

TEST(FractureMesh, FacesBetweenCellsPairUpAcrossTheirParticles) {
  // A face of cell i with particle j across lies on the bisector of i and j; j's cell has the same
  // face with i across, of the same area: the areas of i's triangles towards j and of j's towards
  // i agree, and every triangle not on a bisector lies on the solid's surface. voro++ computes
  // each cell on its own and places a vertex on either side of a cutting plane within an absolute
  // tolerance of 1e-11 (its config.hh), so the two copies of a face differ by about that times
  // their perimeter over the sine of the angles at their vertices: seen up to 1e-8 relative on
  // faces of 1 cm^2 and 2e-14 m^2 on faces of 1e-8 m^2. Bound 1e-6 relative plus 1e-9 h^2.
  const SurfaceMesh surface = test::cylinder_surface(0.03, 0.15, 64);
  const SolidRegion solid(surface);
  const FibreSampling s = sample_fibres(solid, wood::FiberField{}, kSpacing, 5);
  const FractureMesh mesh =
      voronoi_fracture_mesh(s.positions, surface, FibreSamplingRule::reach * kSpacing);
  std::map<std::pair<int, int>, double> area;
  double surface_area = 0;
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    const Eigen::Vector3d a = mesh.rest_vertices.col(mesh.triangles(0, t));
    const Eigen::Vector3d b = mesh.rest_vertices.col(mesh.triangles(1, t));
    const Eigen::Vector3d c = mesh.rest_vertices.col(mesh.triangles(2, t));
    const double A = 0.5 * (b - a).cross(c - a).norm();
    if (mesh.triangle_neighbour[t] == kSurfaceFace)
      surface_area += A;
    else
      area[{mesh.triangle_cell[t], mesh.triangle_neighbour[t]}] += A;
  }
  for (const auto& [key, A] : area) {
    const auto back = area.find({key.second, key.first});
    ASSERT_NE(back, area.end()) << key.first << " -> " << key.second;
    EXPECT_NEAR(A, back->second, 1e-6 * A + 1e-9 * kSpacing * kSpacing)
        << key.first << " " << key.second;
  }
  // The surface triangles cover the prism's surface: 64 sides and two caps.
  const double side = 2 * 0.03 * std::sin(M_PI / 64);
  const double cap = 0.5 * 64 * 0.03 * 0.03 * std::sin(2 * M_PI / 64);
  EXPECT_NEAR(surface_area, 64 * side * 0.15 + 2 * cap, 1e-9 * surface_area);
}

TEST(FractureMesh, PlaneCutsAgreeWithCorefinement) {
  // A cell the surface meets where it is convex is cut by the planes of the triangles it meets
  // (convex_patch.hpp); corefinement intersects the same convex cell with the solid exactly. The
  // two polyhedra are the same: their volumes agree to voro++'s placement of vertices (1e-11 m,
  // about 1e-8 of a 1 cm cell's volume), and the same particles lie across their faces.
  for (const Case& c : solids()) {
    SCOPED_TRACE(c.name);
    const SolidRegion solid(c.surface);
    const FibreSampling s = sample_fibres(solid, wood::FiberField{}, c.spacing, 5);
    const double reach = FibreSamplingRule::reach * c.spacing;
    const std::vector<VoroCell> cells = voro_cells(s.positions, solid, reach);
    const FractureMesh planes = voronoi_fracture_mesh(s.positions, c.surface, reach);
    const FractureMesh corefined =
        voronoi_fracture_mesh(s.positions, c.surface, reach, PlaneCuts::never);
    int cut = 0, crossed = 0;
    for (int i = 0; i < planes.cells(); ++i) {
      EXPECT_EQ(planes.clipped[i], corefined.clipped[i]) << "cell " << i;
      cut += cells[i].fit == CellFit::cut;
      crossed += cells[i].fit == CellFit::crossed;
      if (cells[i].fit != CellFit::cut) continue;
      EXPECT_NEAR(planes.volume[i], corefined.volume[i], 1e-8 * corefined.volume[i])
          << "cell " << i;
      // The particles across the faces: the same set, with the surface.
      std::set<int> a, b;
      for (int t = planes.triangle_offsets[i]; t < planes.triangle_offsets[i + 1]; ++t)
        a.insert(planes.triangle_neighbour[t]);
      for (int t = corefined.triangle_offsets[i]; t < corefined.triangle_offsets[i + 1]; ++t)
        b.insert(corefined.triangle_neighbour[t]);
      EXPECT_EQ(a, b) << "cell " << i;
    }
    std::cout << "  " << c.name << ": " << cut << " cells cut by planes, " << crossed
              << " corefined, of " << planes.cells() << "\n";
    EXPECT_GT(cut, 0);
    // The box and the prism are convex: no cell needs corefinement. The fork's crotch is not.
    if (std::string(c.name) == "fork")
      EXPECT_GT(crossed, 0);
    else
      EXPECT_EQ(crossed, 0);
  }
}

namespace {

/// Solids whose surface is not convex where cells cross it: a gmsh cone (not convex where it is
/// curved: most of its boundary cells), the fork (its crotch) and a notched box (the notch's
/// edges).
std::vector<std::pair<std::string, SurfaceMesh>> non_convex_solids() {
  const GmshTriangles cone =
      skeleton_triangles({{{0, 0, 0}, {0, 0, 0.08}, 0.02, 0.015}}, 0.004, "cone");
  SurfaceMesh cone_surface{cone.vertices, cone.triangles, cone.groups};
  orient_outward(cone_surface);
  return {{"gmsh cone", cone_surface},
          {"fork", test::fork_surface()},
          {"notched box", box_without({0.1, 0.02, 0.02}, {{{0.0475, -1, -1}, {0.0525, 1, 0.01}}})}};
}

/// Each cell of a 6 mm sampling of `surface` that the surface crosses where it is not convex, cut
/// by `cut` (which may decline it) and intersected with the whole closed surface: both exact up
/// to the rounding of the constructed points and voro++'s placement of the cell's vertices (1e-11
/// reach), so the same polyhedron, with the same volume (1e-9) and the same particles across its
/// faces. Returns the cells compared and the cells declined.
template <class Cut>
std::pair<int, int> agreement_with_whole_solid(const SurfaceMesh& surface, Cut cut) {
  const SolidRegion solid(surface);
  const double h = 0.006, reach = FibreSamplingRule::reach * h;
  const FibreSampling s = sample_fibres(solid, wood::FiberField{}, h, 5);
  const std::vector<VoroCell> cells = voro_cells(s.positions, solid, reach);
  int compared = 0, declined = 0;
  for (int i = 0; i < static_cast<int>(cells.size()); ++i) {
    if (cells[i].fit != CellFit::crossed) continue;
    const std::optional<CellSurface> local = cut(s.positions, i, cells[i], solid, reach);
    if (!local) {
      ++declined;
      continue;
    }
    const CellSurface whole =
        intersect_with_closed_surface(s.positions, i, cells[i], surface, reach);
    EXPECT_NEAR(local->volume, whole.volume, 1e-9 * whole.volume) << "cell " << i;
    EXPECT_EQ(std::set<int>(local->neighbour.begin(), local->neighbour.end()),
              std::set<int>(whole.neighbour.begin(), whole.neighbour.end()))
        << "cell " << i;
    ++compared;
  }
  return {compared, declined};
}

}  // namespace

TEST(FractureMesh, CorefinementWithTheNearbyTrianglesAgreesWithTheWholeSolid) {
  // A cell that the floating-point clipping refuses is corefined with the few surface triangles
  // that meet it. It declines a cell only where a piece lies on the plane of the other surface
  // (a cell face on the plane of a surface triangle), left to the whole solid.
  for (const auto& [name, surface] : non_convex_solids()) {
    SCOPED_TRACE(name);
    const auto [compared, declined] = agreement_with_whole_solid(surface, cut_by_surface_patch);
    std::cout << "  " << name << ": " << compared << " cells corefined with their triangles, "
              << declined << " left to the whole solid\n";
    EXPECT_GE(compared, name == "gmsh cone" ? 100 : 1);
  }
}

TEST(FractureMesh, ClippingByThePatchAgreesWithTheWholeSolid) {
  // The floating-point clipping (patch_clipping.hpp) refuses a cell only where a point lies within
  // 1e-9 reach of a plane it is tested against, or the pieces do not close: on these solids, whose
  // points lie in general position against the sampling's cells, few or none.
  for (const auto& [name, surface] : non_convex_solids()) {
    SCOPED_TRACE(name);
    const auto [compared, refused] = agreement_with_whole_solid(surface, clip_to_surface_patch);
    std::cout << "  " << name << ": " << compared << " cells clipped, " << refused << " refused\n";
    EXPECT_GE(compared, name == "gmsh cone" ? 100 : 1);
    EXPECT_GE(compared, 0.9 * (compared + refused));
  }
}

TEST(FractureMesh, VolumesAreTheCellsOfTheSampledModel) {
  // voronoi_cells gives the model's particles the volumes of the same cells: exact where whole,
  // cut by planes or clipped to the surface patch. PlaneCuts::never sends every cell the surface
  // meets to the clipping, which then agrees with the fracture mesh's planes to the rounding of
  // its points (1e-9). The grid estimate, the fallback where the clipping refuses a cell, is
  // measured on the same cells (CrossedVolume::sampled): each of its 8^3 points stands for 1/512
  // of the cell's box, and the points the surface passes between misclassify up to the layer of
  // boxes it crosses, an error of about one layer, 1/8 of the box, per cell, of either sign. Over
  // the cells it averages out: its mean relative error stays below 1/8 and the sums agree within
  // 1 %.
  const SurfaceMesh surface = test::cylinder_surface(0.03, 0.15, 64);
  const SolidRegion solid(surface);
  const double reach = FibreSamplingRule::reach * kSpacing;
  const FibreSampling s = sample_fibres(solid, wood::FiberField{}, kSpacing, 5);
  const FractureMesh mesh = voronoi_fracture_mesh(s.positions, surface, reach);
  const VoronoiCells exact = voronoi_cells(s.positions, solid, 31, reach);
  const VoronoiCells clipped = voronoi_cells(s.positions, solid, 31, reach, PlaneCuts::never);
  const VoronoiCells sampled =
      voronoi_cells(s.positions, solid, 31, reach, PlaneCuts::never, CrossedVolume::sampled);
  EXPECT_EQ(exact.crossed, 0);  // the prism is convex
  EXPECT_EQ(clipped.crossed, clipped.clipped);
  EXPECT_EQ(clipped.sampled, 0);
  EXPECT_EQ(sampled.sampled, sampled.clipped);
  double exact_sum = 0, sampled_sum = 0, relative = 0;
  for (int i = 0; i < mesh.cells(); ++i) {
    // Both are voro++'s volume of the same cell.
    EXPECT_NEAR(exact.volume[i], mesh.volume[i], 1e-12 * mesh.volume[i]);
    EXPECT_NEAR(clipped.volume[i], mesh.volume[i], 1e-9 * mesh.volume[i]);
    if (!mesh.clipped[i]) continue;
    exact_sum += mesh.volume[i];
    sampled_sum += sampled.volume[i];
    relative += std::abs(sampled.volume[i] - mesh.volume[i]) / mesh.volume[i];
  }
  ASSERT_GT(sampled.sampled, 100);
  std::cout << "  " << sampled.sampled << " cells sampled: mean relative error of the estimate "
            << relative / sampled.sampled << ", sums " << sampled_sum << " against " << exact_sum
            << "\n";
  EXPECT_LT(relative / sampled.sampled, 1.0 / 8);
  EXPECT_NEAR(sampled_sum / exact_sum, 1.0, 0.01);
}

TEST(FractureMesh, AJitteredLatticeBoxWithANotchIsFilledByItsCells) {
  // The lattice's solid is the box without its cutouts (box_without): a notch 5 mm wide, cut to
  // mid-depth, between lattice sites; the cells fill the notched box to rounding.
  const wood::Scene scene = wood::parse_scene(
      R"({"name": "notched", "geometry": {"type": "box", "size": [0.1, 0.02, 0.02],
          "cutouts": [[[0.0475, -1, -1], [0.0525, 1, 0.01]]]},
          "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
          "material": {"preset": "sitka-spruce"}, "end_time_s": 0.01,
          "pbd": {"spacing_m": 0.005, "jitter": 0.3}})",
      "notched.json");
  const Numerics numerics = resolve_numerics(scene);
  SurfaceMesh surface;
  const Model model = build_scene_model(scene, numerics, nullptr, &surface);
  const FractureMesh mesh = scene_fracture_mesh(scene, numerics, model, surface);
  const double solid = 0.1 * 0.02 * 0.02 - 0.005 * 0.02 * 0.01;
  double sum = 0;
  for (int i = 0; i < mesh.cells(); ++i) {
    const CellCheck check = check_cell(mesh, i);
    EXPECT_TRUE(check.closed) << "cell " << i;
    EXPECT_GT(check.volume, 0.0) << "cell " << i;
    sum += mesh.volume[i];
  }
  std::cout << "  notched lattice box: " << sum / solid - 1 << " relative\n";
  EXPECT_NEAR(sum / solid, 1.0, kFillTolerance);
}

namespace {

/// A small lattice beam, its mesh and its model.
struct Skinned {
  Model model;
  FractureMesh mesh;
};

Skinned lattice_beam() {
  const wood::Scene scene = test::beam_scene("[0.06, 0.03, 0.02]", R"("end_time_s": 0.01)");
  const Numerics numerics = test::numerics(1, 1);
  Skinned s;
  SurfaceMesh surface;
  s.model = build_scene_model(scene, numerics, nullptr, &surface);
  s.mesh = scene_fracture_mesh(scene, numerics, s.model, surface);
  return s;
}

}  // namespace

TEST(Skinning, AtRestTheMeshIsTheRestMesh) {
  const Skinned s = lattice_beam();
  Eigen::Matrix3Xd x;
  skin_fracture_mesh(s.mesh, s.model, x);
  // Each term is x_j + I (X_v - X_j) = X_v up to two roundings of coordinates below 0.1 m.
  const double scale = s.mesh.rest_vertices.cwiseAbs().maxCoeff();
  EXPECT_LE((x - s.mesh.rest_vertices).cwiseAbs().maxCoeff(), 4 * kEps * scale);
}

TEST(Skinning, ARigidMotionMovesEveryVertexRigidly) {
  Skinned s = lattice_beam();
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Eigen::Vector3d t(0.3, -0.1, 0.05);
  Particles& p = s.model.particles;
  for (int i = 0; i < p.size(); ++i) {
    p.x.col(i) = R * p.rest_x.col(i) + t;
    p.q[static_cast<std::size_t>(i)] = q;
  }
  Eigen::Matrix3Xd x;
  skin_fracture_mesh(s.mesh, s.model, x);
  const Eigen::Matrix3Xd expected = (R * s.mesh.rest_vertices).colwise() + t;
  // Every term is the same rigid map of X_v; the blend of equal terms is that term, up to the
  // rounding of a few products and sums of coordinates below 0.4 m.
  EXPECT_LE((x - expected).cwiseAbs().maxCoeff(), 64 * kEps * 0.4);
}

TEST(Skinning, ARemovedLinkNoLongerMovesTheCell) {
  // Particle j, a neighbour of i, moves; i's cell follows it until the link is cut.
  Skinned s = lattice_beam();
  const ShapeMatchingGroups& G = s.model.groups;
  int g = 0;
  while (G.group_size(g) < 3) ++g;
  const int i = G.centre[g];
  int j = G.members[G.begin(g)] == i ? G.members[G.begin(g) + 1] : G.members[G.begin(g)];
  s.model.particles.x.col(j) += Eigen::Vector3d(0, 0, 1e-3);
  const int v0 = s.mesh.vertex_offsets[i], v1 = s.mesh.vertex_offsets[i + 1];
  Eigen::Matrix3Xd x;
  skin_fracture_mesh(s.mesh, s.model, x);
  const double moved =
      (x.middleCols(v0, v1 - v0) - s.mesh.rest_vertices.middleCols(v0, v1 - v0)).norm();
  EXPECT_GT(moved, 1e-5);
  ASSERT_TRUE(remove_group_member(s.model, g, j));
  skin_fracture_mesh(s.mesh, s.model, x);
  const double scale = s.mesh.rest_vertices.cwiseAbs().maxCoeff();
  EXPECT_LE((x.middleCols(v0, v1 - v0) - s.mesh.rest_vertices.middleCols(v0, v1 - v0))
                .cwiseAbs()
                .maxCoeff(),
            4 * kEps * scale);
}
