#pragma once
// The scene's supports and loads on the mesh ("handles"): which DoFs, faces and quadrature points
// each one selects, the constraints they prescribe, the external loads they apply, and the
// displacement and reaction force measured at each of them after every step.
//
// Regions are boxes or gmsh physical groups (a surface group selects the DoFs of its faces, a
// volume group those of its cells; a force on a surface group is a uniform traction F/A, on a
// volume group a body force F/V over its cells):
//  - clamp: every DoF whose support point lies inside the box is fixed to zero;
//  - roller: the same for the one component along its (axis-aligned) normal;
//  - displacement load: every DoF inside the box of a component the load prescribes
//    (wood::Load::components) follows ramp(t) * value (Dirichlet); the other components are free;
//  - force load: a body force, the semantics shared with pbdwood: the total force ramp(t) * value
//    is spread as a uniform force density b = F / V over the material inside the box, where
//    V = sum of JxW over the quadrature points inside the box (so the discrete resultant is
//    exactly F), integrated at those quadrature points only.
// A handle's displacement is, for Dirichlet handles, the mean over its DoFs per component (the
// imposed value; for a free component of a displacement load, the mean over the region's DoFs of
// that component, which the solution moves), and for force handles the volume mean over the
// material in the box, (1/V) int u dV, which is work-conjugate to the resultant of the uniform
// density. Its reaction force is the force the handle exerts on the body: for Dirichlet handles the
// sum of (f_int - f_ext) over its prescribed DoFs (a component it leaves free carries no reaction:
// 0), for force loads the applied force. A DoF inside several regions belongs to the first handle
// (supports before loads), then to the verification hooks' point constraints and boundary
// displacement (verification_hooks.hpp).
#include <deal.II/base/index_set.h>
#include <deal.II/base/tensor.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/petsc_vector.h>

#include <Eigen/Core>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "fem_reference/discretisation.hpp"
#include "fem_reference/mesh_from_scene.hpp"
#include "fem_reference/region_geometry.hpp"
#include "fem_reference/run_result.hpp"
#include "fem_reference/verification_hooks.hpp"
#include "wood/scene.hpp"

namespace fem_reference {

/// The external loads at one pseudo time, as assembly integrates them.
struct ExternalLoads {
  struct BodyLoad {
    int volume_tag = -1;             ///< physical volume group: its cells' material_id
    const wood::Box* box = nullptr;  ///< else the box
    dealii::Tensor<1, 3> density;    ///< ramp(t) F / V [N/m^3]
  };
  std::vector<BodyLoad> body;
  /// Uniform tractions ramp(t) F / A [Pa] of the surface force loads on each locally owned
  /// boundary face (active cell index, face), in handle order.
  std::map<std::pair<unsigned int, unsigned int>, std::vector<dealii::Tensor<1, 3>>> faces;
  /// Verification hook: locally owned active cell index -> (face, index into `tractions`).
  const std::map<unsigned int, std::vector<std::pair<unsigned int, std::size_t>>>* traction_faces =
      nullptr;
  const std::vector<SurfaceTraction>* tractions = nullptr;
  double load_factor = 0;  ///< scales the hook's tractions
  BoxMembership box;

  /// Adds the body-force densities that act at point x of a cell to b.
  void add_body_loads(dealii::Tensor<1, 3>& b, unsigned int material_id,
                      const Eigen::Vector3d& x) const {
    for (const auto& l : body)
      if (l.volume_tag >= 0 ? material_id == static_cast<unsigned int>(l.volume_tag)
                            : box.inside(*l.box, x))
        b += l.density;
  }
};

class Handles {
 public:
  Handles(const wood::Scene& scene, const VerificationHooks& hooks, const Discretisation& disc);

  /// Selects the regions of every support and load on the distributed DoFs (collective) and
  /// returns their empty histories, supports first, then loads, in scene order. Throws
  /// wood::SceneError for a region that selects nothing or an unsupported roller normal.
  std::vector<HandleHistory> select(const SceneMesh& mesh);

  /// The constraints of the Newton increment du over the locally relevant DoFs: with `increment`
  /// the prescribed DoFs jump from their current values (`ghosted`) to the targets at (time,
  /// load_factor); without it du = 0 there.
  void make_constraints(dealii::AffineConstraints<double>& constraints,
                        const dealii::IndexSet& locally_relevant, double time, double load_factor,
                        bool increment, const dealii::PETScWrappers::MPI::Vector& ghosted) const;

  ExternalLoads loads_at(double time, double load_factor) const;

  /// Appends each handle's displacement and reaction at `time`. `residual` = f_ext - f_int
  /// assembled without constraints (the reaction at the prescribed DoFs).
  void record(double time, const dealii::PETScWrappers::MPI::Vector& solution,
              const dealii::PETScWrappers::MPI::Vector& ghosted,
              const dealii::PETScWrappers::MPI::Vector& residual,
              std::vector<HandleHistory>& histories) const;

 private:
  using Cell = dealii::DoFHandler<3>::active_cell_iterator;
  struct DirichletHandle {
    std::size_t handle;  // index into the histories
    Eigen::Vector3d value = Eigen::Vector3d::Zero();
    const wood::Load* load = nullptr;                      // nullptr for supports
    const wood::Box* box = nullptr;                        // nullptr for a physical group region
    std::set<dealii::types::global_dof_index> group_dofs;  // physical group: its DoFs (relevant)
    // The prescribed components (x, y, z): a roller's one, a displacement load's chosen ones,
    // all three for a clamp.
    wood::Components components = wood::k_all_components;
    std::vector<dealii::types::global_dof_index> dofs;  // locally relevant, prescribed
    // Displacement loads: the region's DoFs of the free components (measured, not constrained;
    // sorted, unique, locally relevant).
    std::vector<dealii::types::global_dof_index> free_dofs;
  };
  struct ForceHandle {
    std::size_t handle;
    const wood::Load* load;
    bool surface = false;  // uniform traction on boundary faces (surface group or hook)
    int volume_tag = -1;   // physical volume group: body force over the cells with this material_id
    std::vector<std::pair<Cell, unsigned int>> faces;  // surface loads: locally owned (cell, face)
    double measure = 0;  // global: volume V of the selected material, or face area A [m^3 | m^2]
  };

  std::vector<HandleHistory> make_handle_list();
  void select_group_dofs();
  void select_dofs_by_support_point();
  bool take_hook_dof(dealii::types::global_dof_index dof, unsigned int c, const Eigen::Vector3d& x);
  void select_force_region(ForceHandle& f);
  void select_traction_faces();
  void check_dirichlet_regions(const std::vector<HandleHistory>& histories) const;
  bool in_load(const ForceHandle& f, const Cell& cell, const Eigen::Vector3d& x) const;
  /// The named physical group of the mesh, or a SceneError naming `key`.
  PhysicalGroup physical_group(const std::string& name, const std::string& key) const;
  void record_dirichlet(const dealii::PETScWrappers::MPI::Vector& solution,
                        const dealii::PETScWrappers::MPI::Vector& residual,
                        std::vector<HandleHistory>& histories) const;
  void record_forces(double time, const dealii::PETScWrappers::MPI::Vector& ghosted,
                     std::vector<HandleHistory>& histories) const;

  const wood::Scene& m_scene;
  const VerificationHooks& m_hooks;
  Discretisation m_disc;
  std::map<std::string, PhysicalGroup> m_groups;
  BoxMembership m_box;
  dealii::IndexSet m_locally_owned;

  std::vector<DirichletHandle> m_dirichlet;
  std::vector<ForceHandle> m_forces;
  // Vector component (x, y, z) of every locally relevant DoF.
  std::map<dealii::types::global_dof_index, unsigned int> m_dof_component;
  // Hook point constraints and boundary displacement: DoF, prescribed value at full load.
  std::vector<std::pair<dealii::types::global_dof_index, double>> m_hook_dofs;
  // Surface-traction hook: locally owned active cell index -> (face, index into the hook list).
  std::map<unsigned int, std::vector<std::pair<unsigned int, std::size_t>>> m_traction_faces;
};

}  // namespace fem_reference
