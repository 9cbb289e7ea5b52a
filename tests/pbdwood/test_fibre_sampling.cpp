// Fill and grow (pbdwood/mesh/fibre_sampling.hpp) and the clipped Voronoi cells
// (pbdwood/mesh/voronoi_cells.hpp) of the resulting sampling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>

#include "mesh_fixtures.hpp"
#include "pbdwood/mesh/fibre_sampling.hpp"
#include "pbdwood/mesh/voronoi_cells.hpp"
#include "wood/fibre_file.hpp"

using namespace pbdwood;
namespace fs = std::filesystem;

namespace {

constexpr double kSpacing = 0.01;  // [m]

wood::FiberField along_x() { return wood::FiberField{}; }

/// Grain on circles about the z axis through (0, -0.15, 0): radii 0.15 to 0.19 m over the box.
wood::FiberField arc_field() {
  wood::FiberField f;
  f.type = wood::FiberField::Type::arc;
  f.center = Eigen::Vector3d(0, -0.15, 0);
  f.axis = Eigen::Vector3d::UnitZ();
  return f;
}

/// Mean angle [rad] between each rod edge and the fibre direction at the edge's midpoint.
double mean_edge_angle(const FibreSampling& s, const wood::FiberField& f, int* edges = nullptr) {
  double sum = 0;
  int count = 0;
  for (const auto& rod : s.rods)
    for (std::size_t k = 0; k + 1 < rod.size(); ++k) {
      const Eigen::Vector3d a = s.positions.col(rod[k]), b = s.positions.col(rod[k + 1]);
      const Eigen::Vector3d L = f.frame_at(0.5 * (a + b)).col(0);
      sum += std::acos(std::min(1.0, std::abs((b - a).normalized().dot(L))));
      ++count;
    }
  if (edges) *edges = count;
  return sum / count;
}

}  // namespace

TEST(FibreSampling, EveryParticleIsInsideAndOnExactlyOneRod) {
  const SolidRegion solid(test::box_surface({0.2, 0.04, 0.04}));
  const FibreSampling s = sample_fibres(solid, along_x(), kSpacing, 7);
  ASSERT_GT(s.positions.cols(), 100);
  for (Eigen::Index i = 0; i < s.positions.cols(); ++i)
    ASSERT_TRUE(solid.inside(s.positions.col(i))) << "particle " << i;
  std::vector<int> seen(s.positions.cols(), 0);
  for (const auto& rod : s.rods)
    for (int i : rod) ++seen[i];
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
}

TEST(FibreSampling, UniformGrainGivesStraightRodsOneSpacingPerEdge) {
  const SolidRegion solid(test::box_surface({0.2, 0.04, 0.04}));
  const FibreSampling s = sample_fibres(solid, along_x(), kSpacing, 7);
  int edges = 0, singles = 0;
  for (const auto& rod : s.rods) {
    singles += rod.size() == 1;
    for (std::size_t k = 0; k + 1 < rod.size(); ++k)
      EXPECT_NEAR((s.positions.col(rod[k + 1]) - s.positions.col(rod[k])).norm(), kSpacing, 1e-15);
  }
  EXPECT_LT(mean_edge_angle(s, along_x(), &edges), 1e-12);
  // Rods run the length of the box: about 20 edges per rod, and few particles are on no rod.
  EXPECT_GT(static_cast<double>(edges) / s.rods.size(), 15.0);
  EXPECT_LT(singles, 0.02 * s.positions.cols());
}

TEST(FibreSampling, CurvedGrainIsFollowedWithinTheMidpointRuleError) {
  // The midpoint rule's chord on a circle of radius r makes the angle h^2 / (8 r^2)... at most
  // h / (2 r) with the chord's own turning: for h = 0.01 m, r >= 0.15 m, under 1/30 rad; the
  // edge direction against L at the chord's midpoint is second order, far below it.
  const SolidRegion solid(test::box_surface({0.1, 0.04, 0.04}));
  const FibreSampling s = sample_fibres(solid, arc_field(), kSpacing, 3);
  const double angle = mean_edge_angle(s, arc_field());
  std::cout << "  mean angle between rod edges and the arc grain: " << angle << " rad\n";
  EXPECT_LT(angle, 1e-3);
  // Each rod stays on its circle: its radius drifts by less than a tenth of the spacing.
  const Eigen::Vector3d c = arc_field().center;
  for (const auto& rod : s.rods) {
    double lo = 1e9, hi = 0;
    for (int i : rod) {
      const Eigen::Vector3d d = s.positions.col(i) - c;
      const double r = std::hypot(d.x(), d.y());
      lo = std::min(lo, r);
      hi = std::max(hi, r);
    }
    EXPECT_LT(hi - lo, 0.1 * kSpacing);
  }
}

TEST(FibreSampling, GrainReadFromAFileIsFollowed) {
  // The arc grain written as samples every 5 mm (a CSV) and read back: the rods follow the
  // interpolated field as closely as they follow a procedural one (the midpoint rule's error,
  // under 1e-3 rad), and the procedural arc itself to within the interpolation's first-order
  // error, h_samples |grad L| = 0.005 / 0.15 = 0.033 rad at worst, a fraction of it on average.
  const fs::path dir = fs::temp_directory_path() / "pbdwood-fibre-file";
  fs::create_directories(dir);
  const wood::FiberField procedural = arc_field();
  {
    std::ofstream csv(dir / "arc.csv");
    csv.precision(17);
    csv << "x,y,z,Lx,Ly,Lz,Rx,Ry,Rz\n";
    for (double x = -0.01; x <= 0.111; x += 0.005)
      for (double y = -0.01; y <= 0.051; y += 0.005)
        for (double z = -0.01; z <= 0.051; z += 0.005) {
          const Eigen::Matrix3d Q = procedural.frame_at({x, y, z});
          csv << x << "," << y << "," << z;
          for (int c = 0; c < 2; ++c)
            for (int a = 0; a < 3; ++a) csv << "," << Q(a, c);
          csv << "\n";
        }
  }
  wood::FiberField from_file;
  from_file.type = wood::FiberField::Type::file;
  from_file.samples = wood::read_fibre_file(dir / "arc.csv", {}, "test: ");
  const SolidRegion solid(test::box_surface({0.1, 0.04, 0.04}));
  const FibreSampling s = sample_fibres(solid, from_file, kSpacing, 3);
  const double own = mean_edge_angle(s, from_file), truth = mean_edge_angle(s, procedural);
  std::cout << "  rod edges against the file's field " << own << " rad, against the arc " << truth
            << " rad\n";
  EXPECT_LT(own, 1e-3);
  EXPECT_LT(truth, 0.5 * 0.005 / 0.15);
}

TEST(FibreSampling, SameSeedSameSamplingOtherSeedAnother) {
  const SolidRegion solid(test::box_surface({0.1, 0.03, 0.03}));
  const FibreSampling a = sample_fibres(solid, along_x(), kSpacing, 11);
  const FibreSampling b = sample_fibres(solid, along_x(), kSpacing, 11);
  const FibreSampling c = sample_fibres(solid, along_x(), kSpacing, 12);
  ASSERT_EQ(a.positions.cols(), b.positions.cols());
  EXPECT_EQ((a.positions - b.positions).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.rods, b.rods);
  EXPECT_TRUE(a.positions.cols() != c.positions.cols() ||
              (a.positions - c.positions).cwiseAbs().maxCoeff() > 0);
}

TEST(FibreSampling, TheVolumeIsCoveredWithoutHoles) {
  // The bounds of FibreSamplingRule::reach: a point at least the margin inside has a seed within
  // the seed distance (5 % for Bridson's sampling not being quite maximal), and a rod particle
  // within the clearance of that seed if a rod deleted it; a point nearer the surface may be a
  // further sqrt(3) margins away (the margin is kept along each axis).
  using Rule = FibreSamplingRule;
  const SolidRegion solid(test::cylinder_surface(0.03, 0.15, 48));
  const FibreSampling s = sample_fibres(solid, along_x(), kSpacing, 5);
  double interior = 0, near_surface = 0;
  const double margin = Rule::margin * kSpacing;
  for (int a = 0; a < 60; ++a)
    for (int b = 0; b < 24; ++b)
      for (int c = 0; c < 24; ++c) {
        const Eigen::Vector3d p(0.15 * (a + 0.5) / 60, -0.03 + 0.06 * (b + 0.5) / 24,
                                -0.03 + 0.06 * (c + 0.5) / 24);
        if (!solid.inside(p)) continue;
        const double d = (s.positions.colwise() - p).colwise().norm().minCoeff();
        (solid.distance_to_surface(p) >= margin ? interior : near_surface) =
            std::max(d, solid.distance_to_surface(p) >= margin ? interior : near_surface);
      }
  std::cout << "  largest distance from a point of the solid to a particle: " << interior / kSpacing
            << " spacings inside, " << near_surface / kSpacing << " near the surface\n";
  const double bound = 1.05 * Rule::seed_distance + Rule::clearance;
  EXPECT_LT(interior, bound * kSpacing);
  EXPECT_LT(near_surface, (bound + std::sqrt(3.0) * Rule::margin) * kSpacing);
  EXPECT_LE(bound + std::sqrt(3.0) * Rule::margin, Rule::reach);
}

TEST(VoronoiCells, VolumesSumToTheSolidsWithinOnePercent) {
  for (const SurfaceMesh& m :
       {test::box_surface({0.2, 0.04, 0.04}), test::cylinder_surface(0.03, 0.15, 48)}) {
    const SolidRegion solid(m);
    const FibreSampling s = sample_fibres(solid, along_x(), kSpacing, 5);
    const VoronoiCells cells =
        voronoi_cells(s.positions, solid, 31, FibreSamplingRule::reach * kSpacing);
    double sum = 0;
    for (double v : cells.volume) {
      EXPECT_GT(v, 0.0);
      sum += v;
    }
    std::cout << "  " << s.positions.cols() << " particles, " << cells.clipped
              << " clipped cells: volume " << sum << " of " << solid.volume() << " m^3 ("
              << sum / solid.volume() - 1 << " relative)\n";
    EXPECT_NEAR(sum / solid.volume(), 1.0, 0.01);
  }
}

TEST(VoronoiCells, NeighboursAreSymmetricBoundedAndNeverCrossAGap) {
  // Two prongs, 0.1 m long and 0.02 m apart, joined at x < 0.03 (a fork's gap): the cells on
  // either side of the gap touch, but their particles are not neighbours.
  const SurfaceMesh fork = test::fork_surface();
  ASSERT_NO_THROW(check_closed_surface(fork, "fork"));
  const SolidRegion solid(fork);
  const FibreSampling s = sample_fibres(solid, along_x(), 0.008, 2);
  const int cap = 24;
  const VoronoiCells cells =
      voronoi_cells(s.positions, solid, cap, FibreSamplingRule::reach * 0.008);
  // Prong A is y < w, prong B y > w + g; beyond the base (x > base) only the gap lies between.
  const double w = 0.02, g = 0.02, base = 0.03;
  int links = 0;
  for (std::size_t i = 0; i < cells.neighbours.size(); ++i) {
    EXPECT_LE(static_cast<int>(cells.neighbours[i].size()), cap);
    for (int j : cells.neighbours[i]) {
      const auto& back = cells.neighbours[j];
      EXPECT_TRUE(std::binary_search(back.begin(), back.end(), static_cast<int>(i)));
      const Eigen::Vector3d a = s.positions.col(i), b = s.positions.col(j);
      EXPECT_TRUE(solid.inside(0.5 * (a + b)));
      const bool across = std::min(a.y(), b.y()) < w && std::max(a.y(), b.y()) > w + g;
      EXPECT_FALSE(across && std::min(a.x(), b.x()) > base) << "link " << i << "-" << j;
      ++links;
    }
  }
  // Not vacuous: the prongs, 2.5 spacings wide, still give each particle 6 neighbours or more
  // on average.
  EXPECT_GT(links, 6 * s.positions.cols());
  EXPECT_NEAR(std::accumulate(cells.volume.begin(), cells.volume.end(), 0.0) / solid.volume(), 1.0,
              0.01);
}
