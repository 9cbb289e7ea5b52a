#pragma once
// Volume meshes for fem_reference from the scene's geometry: the structured hexahedral mesh of a
// box, or a gmsh .msh file (MSH 2.2 or 4.1, ASCII, hexahedra) read with deal.II's
// GridIn::read_msh, which maps the physical tag of a volume to the cells' material_id and the
// physical tag of a boundary surface to the faces' boundary_id. Physical group *names* come from
// the file's $PhysicalNames section (read here: GridIn::read_msh(istream) keeps only the tags).
#include <deal.II/grid/tria.h>

#include <filesystem>
#include <map>
#include <string>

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

/// Reads the hexahedral mesh into `tria` (which must be empty). Errors of the reader are
/// rethrown as wood::SceneError naming the scene file and geometry.file.
void read_gmsh_mesh(dealii::Triangulation<3>& tria, const std::filesystem::path& msh,
                    const std::string& scene_file);

}  // namespace fem_reference
