#include "fem_reference/skeleton_mesh.hpp"

#include <deal.II/base/mpi.h>

#include <exception>
#include <stdexcept>
#include <string>

#include "wood/skeleton_solid.hpp"

namespace fem_reference {

wood::Scene scene_with_skeleton_mesh(const wood::Scene& scene, double edge,
                                     const std::filesystem::path& msh, MPI_Comm comm) {
  if (scene.geometry.type != wood::Geometry::Type::skeleton)
    throw std::logic_error("scene_with_skeleton_mesh: the scene's geometry is not a skeleton");
  // Rank 0 alone meshes (gmsh's model is per process, and one file is enough); the others learn
  // its outcome: 0 done, 1 a scene error, 2 any other error, with the message.
  int code = 0;
  std::string message;
  if (dealii::Utilities::MPI::this_mpi_process(comm) == 0) {
    try {
      wood::write_skeleton_volume_mesh(scene.geometry.skeleton, edge, msh,
                                       scene.file.string() + ": geometry.segments");
    } catch (const wood::SceneError& e) {
      code = 1;
      message = e.what();
    } catch (const std::exception& e) {
      code = 2;
      message = e.what();
    }
  }
  code = dealii::Utilities::MPI::broadcast(comm, code, 0);
  message = dealii::Utilities::MPI::broadcast(comm, message, 0);
  if (code == 1) throw wood::SceneError(message);
  if (code == 2) throw std::runtime_error(message);
  wood::Scene meshed = scene;
  meshed.geometry.mesh_file = msh;
  return meshed;
}

}  // namespace fem_reference
