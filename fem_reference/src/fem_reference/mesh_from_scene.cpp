#include "fem_reference/mesh_from_scene.hpp"

#include <deal.II/grid/grid_in.h>

#include <fstream>
#include <sstream>

#include "wood/scene.hpp"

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

void read_gmsh_mesh(dealii::Triangulation<3>& tria, const std::filesystem::path& msh,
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
    throw wood::SceneError(scene_file + ": geometry.file: " + msh.string() +
                           " is not a hexahedral MSH 2.2/4.1 mesh deal.II can read (" + what + ")");
  }
  if (tria.n_active_cells() == 0)
    throw wood::SceneError(scene_file + ": geometry.file: " + msh.string() + " has no hexahedra");
}

}  // namespace fem_reference
