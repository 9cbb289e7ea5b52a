#include "pbdwood/mesh/voronoi_cells.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <voro++/voro++.hh>

namespace pbdwood {

namespace {

bool segment_inside(const SolidRegion& solid, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  for (double t : {0.25, 0.5, 0.75})
    if (!solid.inside(a + t * (b - a))) return false;
  return true;
}

}  // namespace

std::vector<VoroCell> voro_cells(const Eigen::Matrix3Xd& x, Eigen::Vector3d lo, Eigen::Vector3d hi,
                                 double reach) {
  const Eigen::Index n = x.cols();
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(1e-9 * (hi - lo).norm());
  lo = lo.cwiseMin(x.rowwise().minCoeff()) - pad;
  hi = hi.cwiseMax(x.rowwise().maxCoeff()) + pad;
  // About 5 points per block of the container's grid (voro++'s recommended occupancy).
  const double block = std::cbrt((hi - lo).prod() * 5.0 / std::max<Eigen::Index>(n, 1));
  int nb[3];
  for (int a = 0; a < 3; ++a)
    nb[a] = std::clamp(static_cast<int>((hi[a] - lo[a]) / block), 1, 1024);
  voro::container con(lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z(), nb[0], nb[1], nb[2], false,
                      false, false, 8);
  for (Eigen::Index i = 0; i < n; ++i) con.put(static_cast<int>(i), x(0, i), x(1, i), x(2, i));
  std::vector<VoroCell> cells(n);
  voro::c_loop_all loop(con);
  voro::voronoicell_neighbor c;
  if (loop.start()) do {
      if (!con.compute_cell(c, loop)) continue;
      // The cube of half-width `reach` about the particle: beyond it lies no material of this
      // cell (every point of the solid is nearer than that to some particle). voro++'s nplane
      // (x, y, z) cuts at the plane halfway to the point (x, y, z) relative to the particle.
      for (int a = 0; a < 3; ++a)
        for (double sign : {-1.0, 1.0}) {
          double normal[3] = {0, 0, 0};
          normal[a] = 2 * sign * reach;
          c.nplane(normal[0], normal[1], normal[2], kReachFace);
        }
      VoroCell& r = cells[loop.pid()];
      double px, py, pz;
      loop.pos(px, py, pz);
      r.volume = c.volume();
      c.neighbors(r.neighbours);
      c.face_areas(r.face_areas);
      c.vertices(px, py, pz, r.vertices);
      c.face_vertices(r.face_vertices);
    } while (loop.inc());
  return cells;
}

VoronoiCells voronoi_cells(const Eigen::Matrix3Xd& x, const SolidRegion& solid, int max_neighbours,
                           double reach) {
  const int n = static_cast<int>(x.cols());
  const std::vector<VoroCell> cells = voro_cells(x, solid.lower(), solid.upper(), reach);
  VoronoiCells out;
  out.volume.assign(n, 0.0);
  std::vector<char> crossed(n, 0);
  // Kept links (i < j), and the area of the face they cross.
  std::vector<std::vector<std::pair<int, double>>> links(n);
  constexpr int S = VoronoiCells::kClipSamples;
#pragma omp parallel for schedule(dynamic, 64)
  for (int i = 0; i < n; ++i) {
    const VoroCell& c = cells[i];
    const Eigen::Vector3d xi = x.col(i);
    bool whole = true;
    Eigen::Vector3d lo = xi, hi = xi;
    for (std::size_t v = 0; v + 2 < c.vertices.size(); v += 3) {
      const Eigen::Vector3d p(c.vertices[v], c.vertices[v + 1], c.vertices[v + 2]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      if (whole && !solid.inside(p)) whole = false;
    }
    if (whole) {
      out.volume[i] = c.volume;
    } else {
      crossed[i] = 1;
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
    for (std::size_t k = 0; k < c.neighbours.size(); ++k) {
      const int j = c.neighbours[k];
      if (j > i && segment_inside(solid, xi, x.col(j))) links[i].push_back({j, c.face_areas[k]});
    }
  }
  for (char c : crossed) out.clipped += c;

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
