#include "fem_reference/mesh_from_scene.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria_description.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "fem_reference/region_geometry.hpp"

namespace fem_reference {

std::map<std::string, PhysicalGroup> read_physical_names(const std::filesystem::path& msh,
                                                         const std::string& scene_file) {
  std::ifstream in(msh);
  if (!in) throw wood::SceneError(scene_file + ": geometry.file: cannot read " + msh.string());
  std::map<std::string, PhysicalGroup> groups;
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("$PhysicalNames", 0) == 0) {
      // gmsh reference manual, MSH file format: "numPhysicalNames" then per line
      // "dimension physicalTag "name"".
      std::size_t n = 0;
      in >> n;
      std::getline(in, line);
      for (std::size_t i = 0; i < n && std::getline(in, line); ++i) {
        std::istringstream s(line);
        PhysicalGroup g;
        s >> g.dim >> g.tag;
        const auto open = line.find('"'), close = line.rfind('"');
        if (!s || open == std::string::npos || close <= open)
          throw wood::SceneError(scene_file + ": geometry.file: malformed $PhysicalNames line '" +
                                 line + "' in " + msh.string());
        groups[line.substr(open + 1, close - open - 1)] = g;
      }
      break;
    }
  return groups;
}

CellKind read_gmsh_mesh(dealii::Triangulation<3>& tria, const std::filesystem::path& msh,
                        const std::string& scene_file) {
  std::ifstream in(msh);
  if (!in) throw wood::SceneError(scene_file + ": geometry.file: cannot read " + msh.string());
  dealii::GridIn<3> grid_in;
  grid_in.attach_triangulation(tria);
  try {
    grid_in.read_msh(in);
  } catch (const std::exception& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    throw wood::SceneError(
        scene_file + ": geometry.file: " + msh.string() +
        " is not a hexahedral or tetrahedral MSH 2.2/4.1 mesh deal.II can read (" + what + ")");
  }
  if (tria.n_active_cells() == 0)
    throw wood::SceneError(scene_file + ": geometry.file: " + msh.string() +
                           " has no volume cells");
  if (tria.all_reference_cells_are_hyper_cube()) return CellKind::hexahedra;
  const auto kinds = tria.get_reference_cells();
  if (kinds.size() == 1 && kinds[0] == dealii::ReferenceCells::Tetrahedron)
    return CellKind::tetrahedra;
  std::string names;
  for (const auto& k : kinds) names += (names.empty() ? "" : ", ") + k.to_string();
  throw wood::SceneError(scene_file + ": geometry.file: " + msh.string() + " mixes cell kinds (" +
                         names +
                         "); fem_reference takes a mesh of hexahedra only or of tetrahedra only");
}

bool reads_mesh_file(const wood::Geometry& geometry) {
  return geometry.type == wood::Geometry::Type::mesh ||
         (geometry.type == wood::Geometry::Type::skeleton && !geometry.mesh_file.empty());
}

CellKind scene_cell_kind(const wood::Scene& scene) {
  if (scene.geometry.type == wood::Geometry::Type::skeleton && !reads_mesh_file(scene.geometry))
    throw std::logic_error(
        "scene_cell_kind: a skeleton's mesh must be generated first (scene_with_skeleton_mesh)");
  if (!reads_mesh_file(scene.geometry)) return CellKind::hexahedra;
  dealii::Triangulation<3> serial;
  return read_gmsh_mesh(serial, scene.geometry.mesh_file, scene.file.string());
}

namespace {

using dealii::Point;

// Deterministic pseudo-random number in [-1, 1] from a position, identical on every rank.
double hash_unit(const Point<3>& p, double salt) {
  const double s =
      std::sin(p[0] * 12.9898e3 + p[1] * 78.233e3 + p[2] * 37.719e3 + salt) * 43758.5453;
  return 2.0 * (s - std::floor(s)) - 1.0;
}

// p4est makes every coarse cell a tree of its forest, and the set-up cost grows with the number
// of trees (38 400 for the benchmark's 150 x 16 x 16). The same mesh is built as a coarse mesh
// refined globally k times, k the largest with every axis count divisible by 2^k (150 x 16 x 16:
// 75 x 8 x 8 refined once). The distorted-mesh hook keeps the single-level mesh (its vertex
// perturbation is defined on the coarse vertices).
void make_box(dealii::Triangulation<3>& tria, const Eigen::Vector3d& size,
              const std::vector<unsigned int>& reps, bool single_level) {
  std::vector<unsigned int> coarse = reps;
  unsigned int refinements = 0;
  if (!single_level)
    while (std::all_of(coarse.begin(), coarse.end(), [](unsigned int n) { return n % 2 == 0; })) {
      for (auto& n : coarse) n /= 2;
      ++refinements;
    }
  dealii::GridGenerator::subdivided_hyper_rectangle(tria, coarse, Point<3>(), to_point(size));
  tria.refine_global(refinements);
}

// Cutouts (notches): the cells whose centre lies in a cutout are removed from the serial coarse
// mesh (GridGenerator::create_triangulation_with_removed_cells), which p4est then distributes
// (copy_triangulation). Every rank builds the same serial mesh.
void make_box_with_cutouts(dealii::Triangulation<3>& tria, const wood::Scene& scene,
                           const std::vector<unsigned int>& reps) {
  const auto& cutouts = scene.geometry.cutouts;
  dealii::Triangulation<3> full, cut;
  dealii::GridGenerator::subdivided_hyper_rectangle(full, reps, Point<3>(),
                                                    to_point(scene.geometry.size));
  std::set<dealii::Triangulation<3>::active_cell_iterator> removed;
  std::vector<unsigned int> per_cutout(cutouts.size(), 0);
  for (const auto& cell : full.active_cell_iterators()) {
    const Eigen::Vector3d c = to_eigen(cell->center());
    for (std::size_t k = 0; k < cutouts.size(); ++k)
      if (cutouts[k].contains(c)) {
        removed.insert(cell);
        ++per_cutout[k];
      }
  }
  for (std::size_t k = 0; k < cutouts.size(); ++k)
    if (per_cutout[k] == 0)
      throw wood::SceneError(scene.file.string() + ": geometry.cutouts[" + std::to_string(k) +
                             "]: contains the centre of no cell of the " + std::to_string(reps[0]) +
                             " x " + std::to_string(reps[1]) + " x " + std::to_string(reps[2]) +
                             " mesh, so it would remove nothing; refine the mesh "
                             "(fem.cells_per_m) until the cells resolve the cutout");
  if (removed.size() == full.n_active_cells())
    throw wood::SceneError(scene.file.string() +
                           ": geometry.cutouts: remove every cell of the mesh");
  dealii::GridGenerator::create_triangulation_with_removed_cells(full, removed, cut);
  tria.copy_triangulation(cut);
}

// Moves the interior vertices by up to `fraction` of the smallest cell edge; the boundary
// vertices stay, so the faces of the box stay planar.
void distort_interior(dealii::Triangulation<3>& tria, const Eigen::Vector3d& size,
                      const std::vector<unsigned int>& reps, double fraction) {
  double h = std::numeric_limits<double>::max();
  for (int d = 0; d < 3; ++d) h = std::min(h, size[d] / reps[static_cast<std::size_t>(d)]);
  const double a = fraction * h;
  const double tol = 1e-12 * size.maxCoeff();
  dealii::GridTools::transform(
      [&](const Point<3>& p) {
        for (int d = 0; d < 3; ++d)
          if (std::abs(p[d]) < tol || std::abs(p[d] - size[d]) < tol) return p;
        Point<3> q = p;
        for (int d = 0; d < 3; ++d) q[d] += a * hash_unit(p, 17.0 * d);
        return q;
      },
      tria);
}

// Bounding box over the coarse vertices (every rank of a p4est mesh holds the whole coarse mesh;
// a fully distributed one is passed here as the serial mesh it was made from).
void set_bounding_box(SceneMesh& mesh, const dealii::Triangulation<3>& tria) {
  mesh.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  mesh.hi = -mesh.lo;
  for (const auto& v : tria.get_vertices()) {
    mesh.lo = mesh.lo.cwiseMin(to_eigen(v));
    mesh.hi = mesh.hi.cwiseMax(to_eigen(v));
  }
  mesh.extent = (mesh.hi - mesh.lo).maxCoeff();
}

}  // namespace

SceneMesh make_mesh(dealii::Triangulation<3>& tria, const wood::Scene& scene,
                    const std::array<unsigned int, 3>& cells, const double interior_distortion) {
  SceneMesh mesh;
  const bool from_file = reads_mesh_file(scene.geometry);
  const std::vector<unsigned int> reps(cells.begin(), cells.end());
  if (from_file) {
    read_gmsh_mesh(tria, scene.geometry.mesh_file, scene.file.string());
    mesh.groups = read_physical_names(scene.geometry.mesh_file, scene.file.string());
  } else if (scene.geometry.cutouts.empty()) {
    make_box(tria, scene.geometry.size, reps, interior_distortion != 0);
  } else {
    make_box_with_cutouts(tria, scene, reps);
  }
  set_bounding_box(mesh, tria);
  if (!from_file && interior_distortion > 0)
    distort_interior(tria, scene.geometry.size, reps, interior_distortion);
  return mesh;
}

SceneMesh make_tetrahedral_mesh(dealii::parallel::fullydistributed::Triangulation<3>& tria,
                                const wood::Scene& scene) {
  SceneMesh mesh;
  dealii::Triangulation<3> serial;
  if (!reads_mesh_file(scene.geometry) ||
      read_gmsh_mesh(serial, scene.geometry.mesh_file, scene.file.string()) != CellKind::tetrahedra)
    throw std::logic_error("make_tetrahedral_mesh: the scene's mesh is not tetrahedral");
  mesh.groups = read_physical_names(scene.geometry.mesh_file, scene.file.string());
  set_bounding_box(mesh, serial);
  // The same METIS partition on every rank (the serial mesh and METIS are deterministic); the
  // description of each rank's part carries the material and boundary ids of its cells.
  const MPI_Comm comm = tria.get_communicator();
  dealii::GridTools::partition_triangulation(dealii::Utilities::MPI::n_mpi_processes(comm), serial);
  tria.create_triangulation(
      dealii::TriangulationDescription::Utilities::create_description_from_triangulation(serial,
                                                                                         comm));
  return mesh;
}

}  // namespace fem_reference
