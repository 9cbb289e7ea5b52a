#pragma once
// Volume meshes for fem_reference from the scene's geometry: the structured hexahedral mesh of a
// box, or a gmsh .msh file (MSH 2.2 or 4.1, ASCII, all hexahedra or all tetrahedra) read with
// deal.II's GridIn::read_msh, which maps the physical tag of a volume to the cells' material_id
// and the physical tag of a boundary surface to the faces' boundary_id. Physical group *names*
// come from the file's $PhysicalNames section (read here: GridIn::read_msh(istream) keeps only the
// tags). Hexahedral meshes are distributed by p4est (parallel::distributed::Triangulation);
// p4est cannot hold simplices, so a tetrahedral mesh is read whole on every rank, partitioned by
// METIS (GridTools::partition_triangulation) and handed to a
// parallel::fullydistributed::Triangulation, which keeps each rank's cells and one ghost layer.
#include <deal.II/distributed/fully_distributed_tria.h>
#include <deal.II/grid/tria.h>

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <string>

#include "wood/scene.hpp"

namespace fem_reference {

/// A named gmsh physical group: dimension (2 = surface, 3 = volume) and its tag.
struct PhysicalGroup {
  int dim = 0;
  int tag = 0;
};

/// name -> group, from the $PhysicalNames section of a .msh file (empty if it has none).
/// Throws wood::SceneError "FILE: geometry.file: problem" for unreadable files.
std::map<std::string, PhysicalGroup> read_physical_names(const std::filesystem::path& msh,
                                                         const std::string& scene_file);

/// The kind of the cells of a mesh; a mesh holds one kind only.
enum class CellKind { hexahedra, tetrahedra };

/// Reads the mesh into `tria` (which must be empty) and returns its kind. Errors of the reader,
/// an empty mesh and a mesh that mixes cell kinds are wood::SceneError naming the scene file and
/// geometry.file. `tria` must be serial for a tetrahedral file (p4est holds hexahedra only).
CellKind read_gmsh_mesh(dealii::Triangulation<3>& tria, const std::filesystem::path& msh,
                        const std::string& scene_file);

/// Whether the scene's cells come from a .msh file: geometry.type "mesh", or a skeleton whose
/// mesh has been generated (skeleton_mesh.hpp sets geometry.mesh_file).
bool reads_mesh_file(const wood::Geometry& geometry);

/// The cell kind of the scene's mesh: hexahedra for a box; for a mesh file (reads_mesh_file) the
/// file is read into a serial triangulation to find out (read_gmsh_mesh, with its errors). A
/// skeleton whose mesh has not been generated is a std::logic_error. Every rank passes the same
/// scene.
CellKind scene_cell_kind(const wood::Scene& scene);

/// The mesh of a scene as the problem needs to know it besides the triangulation.
struct SceneMesh {
  std::map<std::string, PhysicalGroup> groups;  ///< gmsh physical names (mesh geometry only)
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  ///< bounding box
  double extent = 1;  ///< largest edge of the bounding box [m] (tolerances)
};

/// Builds the scene's mesh into `tria` (empty; every rank passes the same arguments):
///  - a mesh file (reads_mesh_file): the .msh file (read_gmsh_mesh, read_physical_names);
///  - a box of `cells` hexahedra per axis, without the cells whose centre lies in a cutout;
///  - `interior_distortion` > 0 (verification hook, box without cutouts): every interior vertex
///    moved by up to that fraction of the smallest cell edge, in a deterministic pseudo-random
///    direction.
/// Throws wood::SceneError for a cutout that removes no cell or every cell.
SceneMesh make_mesh(dealii::Triangulation<3>& tria, const wood::Scene& scene,
                    const std::array<unsigned int, 3>& cells, double interior_distortion);

/// Builds the scene's tetrahedral .msh mesh (a file, or a skeleton's generated mesh) into `tria`
/// (empty; collective, every rank passes the same arguments): every rank reads the whole file,
/// METIS partitions the cells into one part per rank, and each rank keeps its part and the ghost
/// layer around it.
SceneMesh make_tetrahedral_mesh(dealii::parallel::fullydistributed::Triangulation<3>& tria,
                                const wood::Scene& scene);

}  // namespace fem_reference
