#include "pbdwood/mesh/voronoi_cells.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <voro++/voro++.hh>

#include "pbdwood/mesh/convex_patch.hpp"
#include "pbdwood/mesh/patch_clipping.hpp"

namespace pbdwood {

namespace {

bool segment_inside(const SolidRegion& solid, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  for (double t : {0.25, 0.5, 0.75})
    if (!solid.inside(a + t * (b - a))) return false;
  return true;
}

}  // namespace

std::vector<VoroCell> voro_cells(const Eigen::Matrix3Xd& x, const SolidRegion& solid, double reach,
                                 PlaneCuts cuts) {
  const Eigen::Index n = x.cols();
  // voro++ decides the side of a cutting plane (normal v through v / 2) by 2 p . v - |v|^2 against
  // an absolute tolerance of 1e-11 (its config.hh), meant for coordinates of order one: it works
  // here in units of the reach, where that places a vertex within about 1e-11 reaches of its plane.
  const double unit = reach;
  Eigen::Vector3d lo = solid.lower(), hi = solid.upper();
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(1e-9 * (hi - lo).norm());
  lo = (lo.cwiseMin(x.rowwise().minCoeff()) - pad) / unit;
  hi = (hi.cwiseMax(x.rowwise().maxCoeff()) + pad) / unit;
  // About 5 points per block of the container's grid (voro++'s recommended occupancy).
  const double block = std::cbrt((hi - lo).prod() * 5.0 / std::max<Eigen::Index>(n, 1));
  int nb[3];
  for (int a = 0; a < 3; ++a)
    nb[a] = std::clamp(static_cast<int>((hi[a] - lo[a]) / block), 1, 1024);
  std::vector<VoroCell> cells(n);
  std::string error;
  // A voro++ container computes one cell at a time: each thread fills its own with every particle
  // and computes the cells of the particles i with i mod threads its own number.
#pragma omp parallel
  {
    const int threads = omp_get_num_threads(), me = omp_get_thread_num();
    voro::container con(lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z(), nb[0], nb[1], nb[2], false,
                        false, false, 8);
    for (Eigen::Index i = 0; i < n; ++i)
      con.put(static_cast<int>(i), x(0, i) / unit, x(1, i) / unit, x(2, i) / unit);
    voro::c_loop_all loop(con);
    voro::voronoicell_neighbor c;
    std::vector<HalfSpace> planes;
    const auto world_vertices = [&](double px, double py, double pz, std::vector<double>& v) {
      c.vertices(px, py, pz, v);
      for (double& coordinate : v) coordinate *= unit;
    };
    const auto world_areas = [&](std::vector<double>& a) {
      c.face_areas(a);
      for (double& area : a) area *= unit * unit;
    };
    if (loop.start()) do {
        if (loop.pid() % threads != me || !con.compute_cell(c, loop)) continue;
        // The cube of half-width `reach` (one unit) about the particle: beyond it lies no material
        // of this cell (every point of the solid is nearer than that to some particle). voro++'s
        // nplane (x, y, z) cuts at the plane halfway to the point (x, y, z) relative to the
        // particle.
        for (int a = 0; a < 3; ++a)
          for (double sign : {-1.0, 1.0}) {
            double normal[3] = {0, 0, 0};
            normal[a] = 2 * sign;
            c.nplane(normal[0], normal[1], normal[2], kReachFace);
          }
        const int i = loop.pid();
        VoroCell& r = cells[i];
        double px, py, pz;
        loop.pos(px, py, pz);
        const Eigen::Vector3d site = x.col(i);
        c.neighbors(r.ring);
        world_areas(r.ring_areas);
        world_vertices(px, py, pz, r.vertices);
        c.face_vertices(r.face_vertices);
        const SurfaceNear near = surface_planes(solid, site, r.vertices,
                                                convex_faces(r.vertices, r.face_vertices), planes);
        r.fit = near == SurfaceNear::none                                        ? CellFit::inside
                : near == SurfaceNear::convex && cuts == PlaneCuts::where_convex ? CellFit::cut
                                                                                 : CellFit::crossed;
        if (r.fit == CellFit::cut) {
          // The plane n . p = offset at distance d from the particle is voro++'s plane halfway to
          // the point 2 d n relative to it.
          for (const HalfSpace& h : planes) {
            const double d = (h.offset - h.normal.dot(site)) / unit;
            const Eigen::Vector3d v = 2 * d * h.normal;
            if (!c.nplane(v.x(), v.y(), v.z(), v.squaredNorm(), kSurfacePlaneFace)) {
#pragma omp critical(voro_cells_error)
              error = "voro_cells: a surface plane removed the cell of particle " +
                      std::to_string(i) + ", which lies inside it";
            }
          }
          world_vertices(px, py, pz, r.vertices);
          c.neighbors(r.neighbours);
          world_areas(r.face_areas);
        } else {
          r.neighbours = r.ring;
          r.face_areas = r.ring_areas;
        }
        r.volume = c.volume() * unit * unit * unit;
        if (r.fit == CellFit::cut) c.face_vertices(r.face_vertices);
      } while (loop.inc());
  }
  if (!error.empty()) throw std::logic_error(error);
  return cells;
}

VoronoiCells voronoi_cells(const Eigen::Matrix3Xd& x, const SolidRegion& solid, int max_neighbours,
                           double reach, PlaneCuts cuts, CrossedVolume crossed_volume) {
  const int n = static_cast<int>(x.cols());
  const std::vector<VoroCell> cells = voro_cells(x, solid, reach, cuts);
  VoronoiCells out;
  out.volume.assign(n, 0.0);
  std::vector<char> crossed(n, 0), sampled(n, 0);
  // Kept links (i < j), and the area of the face they cross.
  std::vector<std::vector<std::pair<int, double>>> links(n);
  constexpr int S = VoronoiCells::kClipSamples;
#pragma omp parallel for schedule(dynamic, 64)
  for (int i = 0; i < n; ++i) {
    const VoroCell& c = cells[i];
    const Eigen::Vector3d xi = x.col(i);
    crossed[i] = c.fit == CellFit::crossed;
    std::optional<CellSurface> clipped;
    if (crossed[i] && crossed_volume == CrossedVolume::clipped)
      clipped = clip_to_surface_patch(x, i, c, solid, reach);
    if (!crossed[i]) {
      out.volume[i] = c.volume;
    } else if (clipped) {
      out.volume[i] = clipped->volume;
    } else {
      sampled[i] = 1;
      Eigen::Vector3d lo = xi, hi = xi;
      for (std::size_t v = 0; v + 2 < c.vertices.size(); v += 3) {
        const Eigen::Vector3d p(c.vertices[v], c.vertices[v + 1], c.vertices[v + 2]);
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      // A point p is in the cell of i iff no Voronoi neighbour j is closer to it.
      const Eigen::Vector3d step = (hi - lo) / S;
      int in_cell = 0, in_solid = 0;
      for (int a = 0; a < S; ++a)
        for (int b = 0; b < S; ++b)
          for (int k = 0; k < S; ++k) {
            const Eigen::Vector3d p =
                lo + (Eigen::Vector3d(a, b, k).array() + 0.5).matrix().cwiseProduct(step);
            const double di = (p - xi).squaredNorm();
            bool mine = true;
            for (int j : c.neighbours)
              if (j >= 0 && (p - x.col(j)).squaredNorm() < di) {
                mine = false;
                break;
              }
            if (!mine) continue;
            ++in_cell;
            in_solid += solid.inside(p);
          }
      // The particle lies in its cell and in the solid: at least one sample's share is its, so
      // that no particle is left without volume (and mass) by the sampling.
      out.volume[i] = c.volume * std::max(in_solid, 1) / std::max(in_cell, 1);
    }
    for (std::size_t k = 0; k < c.ring.size(); ++k) {
      const int j = c.ring[k];
      if (j > i && segment_inside(solid, xi, x.col(j))) links[i].push_back({j, c.ring_areas[k]});
    }
  }
  for (int i = 0; i < n; ++i) {
    out.clipped += cells[i].fit != CellFit::inside;
    out.crossed += crossed[i];
    out.sampled += sampled[i];
  }

  // Symmetric lists; then the links through the smallest faces go first where a particle has too
  // many (each dropped link leaves both ends).
  std::vector<std::map<int, double>> adjacency(n);
  for (int i = 0; i < n; ++i)
    for (const auto& [j, area] : links[i]) {
      adjacency[i][j] = area;
      adjacency[j][i] = area;
    }
  for (int i = 0; i < n; ++i)
    while (static_cast<int>(adjacency[i].size()) > max_neighbours) {
      const auto smallest =
          std::min_element(adjacency[i].begin(), adjacency[i].end(),
                           [](const auto& a, const auto& b) { return a.second < b.second; });
      const int j = smallest->first;
      adjacency[i].erase(smallest);
      adjacency[j].erase(i);
    }
  out.neighbours.resize(n);
  for (int i = 0; i < n; ++i)
    for (const auto& [j, area] : adjacency[i]) out.neighbours[i].push_back(j);
  return out;
}

}  // namespace pbdwood
