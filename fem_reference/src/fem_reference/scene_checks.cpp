#include "fem_reference/scene_checks.hpp"

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace fem_reference {

DamageModel damage_model(const wood::Scene& scene, const ProblemSettings& settings,
                         const LinearBackend& backend) {
  const wood::Material& mat = scene.material;
  const auto& f = mat.strength;
  const bool has_strengths = f.f_t0 > 0 && f.f_c0 > 0 && f.f_t90 > 0 && f.f_c90 > 0 &&
                             f.f_vLR > 0 && f.f_vLT > 0 && f.f_vRT > 0 && mat.fracture.G_f0 > 0 &&
                             mat.fracture.G_f90 > 0;
  DamageModel model;
  model.damage = settings.damage.value_or(has_strengths);
  if (model.damage && backend.elastic_only())
    throw wood::SceneError(scene.file.string() +
                           ": fem.linear_solver: \"matrix_free\" is for elastic runs only, and "
                           "the damage model is active (the material has every strength and "
                           "fracture energy); use \"amg\", or set fem.damage to false");
  if (model.damage && !has_strengths)
    throw wood::SceneError(scene.file.string() +
                           ": material: the damage model needs every strength and fracture energy");
  model.strength = f;
  model.energy = mat.fracture;
  model.S0 = mat.elastic.compliance();
  model.C0 = mat.elastic.stiffness();
  model.E_L = mat.elastic.E_L;
  model.E_R = mat.elastic.E_R;
  model.E_T = mat.elastic.E_T;
  if (model.damage) model.compression = compression_laws(mat);
  model.viscosity_s = settings.viscosity_s;
  model.consistent_tangent = settings.consistent_tangent;
  model.implex = settings.implex;
  if (model.damage && model.consistent_tangent && !backend.direct())
    throw wood::SceneError(
        scene.file.string() +
        ": fem.tangent: \"consistent\" is not symmetric positive definite in "
        "softening and needs the direct solver (preconditioner mumps), not CG + " +
        settings.linear.preconditioner);
  return model;
}

namespace {

// Linear softening without snap-back of the local law needs eps_f > eps_0, i.e.
// r_f = 2 G E / (f^2 h) > 1: h < 2 G E / f^2 (twice Hillerborg's characteristic length).
// A scene whose mesh is too coarse for its material is bad input (exit 2): the key is the one
// that sets the resolution.
void check_crack_band(const wood::Scene& scene, const DamageModel& model, double h_fibre_max,
                      double h_matrix_max) {
  const wood::Material& mat = scene.material;
  const auto& f = mat.strength;
  const double E_90 = std::max(model.E_R, model.E_T);
  const double h_fibre = 2 * mat.fracture.G_f0 * model.E_L / (f.f_t0 * f.f_t0);
  const double h_matrix = 2 * mat.fracture.G_f90 * E_90 / (f.f_t90 * f.f_t90);
  const bool fibre_fails = !(h_fibre_max < h_fibre);
  if (fibre_fails || !(h_matrix_max < h_matrix))
    throw wood::SceneError(
        scene.file.string() +
        // The key that sets the resolution: a mesh file's, else the cell density.
        (scene.geometry.type == wood::Geometry::Type::mesh ? ": geometry.file"
                                                           : ": fem.cells_per_m") +
        ": crack band: cell width h = " + std::to_string(fibre_fails ? h_fibre_max : h_matrix_max) +
        " m along " + (fibre_fails ? "L" : "R or T") +
        " is too large for snap-back-free softening; need h < 2 G E / f^2 = " +
        std::to_string(fibre_fails ? h_fibre : h_matrix) + " m (" +
        (fibre_fails ? "fibre" : "matrix") + " tension); refine the mesh");
}

}  // namespace

void check_material_points(const wood::Scene& scene, const DamageModel& model,
                           MaterialPointSurvey survey, MPI_Comm comm) {
  using dealii::Utilities::MPI::logical_or;
  if (logical_or(survey.on_fibre_axis, comm))
    throw wood::SceneError(scene.file.string() +
                           ": fibers.center: the arc's axis passes through a quadrature point of "
                           "the body, where the radial direction is undefined; move the axis off "
                           "the body");
  // A region that holds no cell centre keeps nothing elastic: a typo, like a support that
  // selects no node.
  for (std::size_t k = 0; k < survey.cells_in_elastic_region.size(); ++k)
    if (dealii::Utilities::MPI::sum(survey.cells_in_elastic_region[k], comm) == 0)
      throw wood::SceneError(scene.file.string() + ": fem.elastic_regions[" + std::to_string(k) +
                             "]: contains no cell centre of the mesh, so it keeps nothing elastic");
  const double h_fibre_max = dealii::Utilities::MPI::max(survey.h_fibre_max, comm);
  const double h_matrix_max = dealii::Utilities::MPI::max(survey.h_matrix_max, comm);
  if (model.damage) check_crack_band(scene, model, h_fibre_max, h_matrix_max);
}

}  // namespace fem_reference
