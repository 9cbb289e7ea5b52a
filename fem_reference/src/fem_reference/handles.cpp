#include "fem_reference/handles.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>

#include <algorithm>
#include <cmath>

namespace fem_reference {

using namespace dealii;

namespace {

// Ramp of a load at pseudo time t. Without any ramp in the scene every load is applied in full
// from the first step.
double ramp(const wood::Load& load, double t) { return load.ramp_factor(t); }

}  // namespace

Handles::Handles(const wood::Scene& scene, const VerificationHooks& hooks,
                 const Discretisation& disc)
    : m_scene(scene), m_hooks(hooks), m_disc(disc) {}

std::vector<HandleHistory> Handles::select(const SceneMesh& mesh) {
  m_groups = mesh.groups;
  m_box = BoxMembership(mesh.extent);
  m_locally_owned = m_disc.dof_handler.locally_owned_dofs();
  // Vector component of each DoF, to pick value[c] of prescribed displacements and to sum
  // reactions per direction.
  m_dof_component.clear();
  const FiniteElement<3>& fe = m_disc.dof_handler.get_fe();
  std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
  for (const auto& cell : m_disc.dof_handler.active_cell_iterators()) {
    if (cell->is_artificial()) continue;
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < dofs.size(); ++i)
      m_dof_component.emplace(dofs[i], fe.system_to_component_index(i).first);
  }
  std::vector<HandleHistory> histories = make_handle_list();
  select_group_dofs();
  select_dofs_by_support_point();
  for (auto& f : m_forces) select_force_region(f);
  select_traction_faces();
  check_dirichlet_regions(histories);
  return histories;
}

std::vector<HandleHistory> Handles::make_handle_list() {
  std::vector<HandleHistory> histories;
  m_dirichlet.clear();
  m_forces.clear();
  m_hook_dofs.clear();
  for (std::size_t k = 0; k < m_scene.supports.size(); ++k) {
    const wood::Support& s = m_scene.supports[k];
    const bool roller = s.type == wood::Support::Type::roller;
    histories.push_back(
        {s.name, roller ? HandleHistory::Kind::roller : HandleHistory::Kind::clamp, {}, {}});
    DirichletHandle d;
    d.handle = histories.size() - 1;
    d.box = s.physical_group.empty() ? &s.box : nullptr;
    if (roller) {
      // n . u = 0 with n along a coordinate axis fixes that component alone. A general normal
      // would need a linear constraint across the components of a node (not done yet).
      Eigen::Index axis = 0;
      if (s.normal.cwiseAbs().maxCoeff(&axis) < 1 - 1e-12)
        throw wood::SceneError(m_scene.file.string() + ": supports[" + std::to_string(k) +
                               "].normal: fem_reference supports roller normals along a "
                               "coordinate axis only");
      d.components = wood::Components{};  // all false
      d.components[static_cast<std::size_t>(axis)] = true;
    }
    m_dirichlet.push_back(d);
  }
  for (const auto& l : m_scene.loads) {
    const bool force = l.type == wood::Load::Type::force;
    histories.push_back(
        {l.name, force ? HandleHistory::Kind::force : HandleHistory::Kind::displacement, {}, {}});
    if (force) {
      ForceHandle f;
      f.handle = histories.size() - 1;
      f.load = &l;
      m_forces.push_back(f);
    } else {
      DirichletHandle d;
      d.handle = histories.size() - 1;
      d.load = &l;
      d.box = l.physical_group.empty() ? &l.box : nullptr;
      d.value = l.value;
      d.components = l.components;
      m_dirichlet.push_back(d);
    }
  }
  return histories;
}

PhysicalGroup Handles::physical_group(const std::string& name, const std::string& key) const {
  const auto it = m_groups.find(name);
  if (it != m_groups.end() && (it->second.dim == 2 || it->second.dim == 3)) return it->second;
  std::string known;
  for (const auto& [n, g] : m_groups)
    if (g.dim >= 2) known += (known.empty() ? "" : ", ") + n;
  const std::string mesh = m_scene.geometry.type == wood::Geometry::Type::skeleton
                               ? "the skeleton's generated mesh"
                               : m_scene.geometry.mesh_file.string();
  throw wood::SceneError(m_scene.file.string() + ": " + key + ": no physical surface or volume '" +
                         name + "' in " + mesh + " (it has: " + (known.empty() ? "none" : known) +
                         ")");
}

// Physical-group regions: the DoFs of the group's boundary faces (surface) or cells (volume),
// over locally owned and ghost cells.
void Handles::select_group_dofs() {
  const std::size_t n_supports = m_scene.supports.size();
  const FiniteElement<3>& fe = m_disc.dof_handler.get_fe();
  for (auto& d : m_dirichlet) {
    if (d.box != nullptr) continue;
    const std::size_t i = d.handle;  // supports first, then loads, in scene order
    const std::string& name = i < n_supports ? m_scene.supports[i].physical_group
                                             : m_scene.loads[i - n_supports].physical_group;
    const std::string key = i < n_supports
                                ? "supports[" + std::to_string(i) + "].physical_group"
                                : "loads[" + std::to_string(i - n_supports) + "].physical_group";
    const PhysicalGroup g = physical_group(name, key);
    std::vector<types::global_dof_index> cell_dofs(fe.n_dofs_per_cell()),
        face_dofs(fe.n_dofs_per_face());
    for (const auto& cell : m_disc.dof_handler.active_cell_iterators()) {
      if (cell->is_artificial()) continue;
      if (g.dim == 3) {
        if (cell->material_id() != static_cast<types::material_id>(g.tag)) continue;
        cell->get_dof_indices(cell_dofs);
        d.group_dofs.insert(cell_dofs.begin(), cell_dofs.end());
      } else {
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() &&
              cell->face(f)->boundary_id() == static_cast<types::boundary_id>(g.tag)) {
            cell->face(f)->get_dof_indices(face_dofs);
            d.group_dofs.insert(face_dofs.begin(), face_dofs.end());
          }
      }
    }
  }
}

// DoFs by support point, over locally owned and ghost cells, so that every rank knows the
// constraints of all its locally relevant DoFs.
void Handles::select_dofs_by_support_point() {
  const FiniteElement<3>& fe = m_disc.dof_handler.get_fe();
  const Quadrature<3> support_q(fe.get_unit_support_points());
  FEValues<3> fe_values(m_disc.mapping, fe, support_q, update_quadrature_points);
  std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
  std::set<types::global_dof_index> owned;  // DoFs that a handle or a hook has taken
  for (const auto& cell : m_disc.dof_handler.active_cell_iterators()) {
    if (cell->is_artificial()) continue;
    fe_values.reinit(cell);
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < dofs.size(); ++i) {
      const Eigen::Vector3d x = to_eigen(fe_values.quadrature_point(i));
      const unsigned int c = fe.system_to_component_index(i).first;
      const auto in_region = [&](const DirichletHandle& d) {
        return d.box != nullptr ? m_box.inside(*d.box, x) : d.group_dofs.count(dofs[i]) != 0;
      };
      // A displacement load measures its free components wherever the DoF is constrained.
      for (DirichletHandle& d : m_dirichlet)
        if (d.load != nullptr && !d.components[c] && in_region(d)) d.free_dofs.push_back(dofs[i]);
      if (owned.count(dofs[i]) != 0) continue;
      bool taken = false;
      for (std::size_t k = 0; k < m_dirichlet.size() && !taken; ++k) {
        DirichletHandle& d = m_dirichlet[k];
        if (d.components[c] && in_region(d)) {
          d.dofs.push_back(dofs[i]);
          taken = true;
        }
      }
      if (taken || take_hook_dof(dofs[i], c, x)) owned.insert(dofs[i]);
    }
  }
  for (DirichletHandle& d : m_dirichlet) {
    std::sort(d.free_dofs.begin(), d.free_dofs.end());
    d.free_dofs.erase(std::unique(d.free_dofs.begin(), d.free_dofs.end()), d.free_dofs.end());
  }
}

// Verification hooks: point constraints, then the boundary displacement (box geometry; distorted
// meshes keep their boundary vertices and planar faces, so the support-point test is exact).
bool Handles::take_hook_dof(const types::global_dof_index dof, const unsigned int c,
                            const Eigen::Vector3d& x) {
  const double tol = 1e-10 * m_box.extent();
  bool taken = false;
  for (const auto& pc : m_hooks.point_constraints)
    if (pc.component == c && (pc.point - x).norm() < tol) {
      m_hook_dofs.emplace_back(dof, pc.value);
      taken = true;
    }
  if (taken || !m_hooks.boundary_displacement) return taken;
  const Eigen::Vector3d size = m_scene.geometry.size;
  bool on_boundary = false;
  for (int d = 0; d < 3; ++d)
    on_boundary = on_boundary || std::abs(x[d]) < tol || std::abs(x[d] - size[d]) < tol;
  if (on_boundary) m_hook_dofs.emplace_back(dof, m_hooks.boundary_displacement(x)[c]);
  return on_boundary;
}

bool Handles::in_load(const ForceHandle& f, const Cell& cell, const Eigen::Vector3d& x) const {
  return f.volume_tag >= 0 ? cell->material_id() == static_cast<unsigned int>(f.volume_tag)
                           : m_box.inside(f.load->box, x);
}

// Force loads: the material inside the box, measured at the quadrature points that assembly
// integrates the load at (so the discrete resultant equals the total force exactly); surface
// loads the boundary faces of their physical surface, or (hook) whose centre is inside the box.
void Handles::select_force_region(ForceHandle& f) {
  f.surface = std::find(m_hooks.surface_loads.begin(), m_hooks.surface_loads.end(), f.load->name) !=
              m_hooks.surface_loads.end();
  int surface_tag = -1;
  if (!f.load->physical_group.empty()) {
    const std::size_t l = f.handle - m_scene.supports.size();
    const PhysicalGroup g =
        physical_group(f.load->physical_group, "loads[" + std::to_string(l) + "].physical_group");
    f.surface = g.dim == 2;
    (g.dim == 2 ? surface_tag : f.volume_tag) = g.tag;
  }
  const auto face_selected = [&](const Cell& cell, unsigned int face) {
    return cell->face(face)->at_boundary() &&
           (surface_tag >= 0
                ? cell->face(face)->boundary_id() == static_cast<types::boundary_id>(surface_tag)
                : m_box.inside(f.load->box, to_eigen(cell->face(face)->center())));
  };
  FEValues<3> fe_q(m_disc.mapping, m_disc.dof_handler.get_fe(), m_disc.quadrature,
                   update_quadrature_points | update_JxW_values);
  double measure = 0;
  for (const auto& cell : m_disc.dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    if (f.surface) {
      for (const unsigned int face : cell->face_indices())
        if (face_selected(cell, face)) {
          f.faces.emplace_back(cell, face);
          measure += cell->face(face)->measure();
        }
    } else {
      fe_q.reinit(cell);
      for (unsigned int q = 0; q < m_disc.quadrature.size(); ++q)
        if (in_load(f, cell, to_eigen(fe_q.quadrature_point(q)))) measure += fe_q.JxW(q);
    }
  }
  f.measure = Utilities::MPI::sum(measure, m_disc.comm);
  if (!(f.measure > 0))
    throw wood::SceneError(m_scene.file.string() + ": loads: '" + f.load->name +
                           (f.surface ? "': its box contains the centre of no boundary face"
                                      : "': its box contains no quadrature point of the mesh "
                                        "(a force load is a body force over the material in "
                                        "its box; make the box at least one cell thick)"));
}

void Handles::select_traction_faces() {
  m_traction_faces.clear();
  for (std::size_t k = 0; k < m_hooks.surface_tractions.size(); ++k) {
    double area = 0;
    for (const auto& cell : m_disc.dof_handler.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      for (const unsigned int face : cell->face_indices())
        if (cell->face(face)->at_boundary() &&
            m_box.inside(m_hooks.surface_tractions[k].box, to_eigen(cell->face(face)->center()))) {
          m_traction_faces[cell->active_cell_index()].emplace_back(face, k);
          area += cell->face(face)->measure();
        }
    }
    if (!(Utilities::MPI::sum(area, m_disc.comm) > 0))
      throw std::invalid_argument("surface_tractions[" + std::to_string(k) +
                                  "]: its box contains the centre of no boundary face");
  }
}

void Handles::check_dirichlet_regions(const std::vector<HandleHistory>& histories) const {
  for (const auto& d : m_dirichlet) {
    const auto n = Utilities::MPI::sum(static_cast<unsigned long long>(d.dofs.size()), m_disc.comm);
    if (n == 0)
      throw wood::SceneError(m_scene.file.string() + ": " +
                             (d.load != nullptr ? "loads: '" : "supports: '") +
                             histories[d.handle].name +
                             (d.box != nullptr ? "': its box contains no mesh node"
                                               : "': its physical group holds no DoF"));
  }
}

void Handles::make_constraints(AffineConstraints<double>& constraints,
                               const IndexSet& locally_relevant, const double time,
                               const double load_factor, const bool increment,
                               const PETScWrappers::MPI::Vector& ghosted) const {
  constraints.clear();
  constraints.reinit(locally_relevant);
  const auto constrain = [&](types::global_dof_index dof, double target) {
    constraints.add_line(dof);
    if (increment) constraints.set_inhomogeneity(dof, target - ghosted(dof));
  };
  for (const auto& d : m_dirichlet) {
    const double f = d.load != nullptr ? ramp(*d.load, time) : 0.0;
    for (const auto dof : d.dofs) constrain(dof, f * d.value[m_dof_component.at(dof)]);
  }
  for (const auto& [dof, value] : m_hook_dofs) constrain(dof, load_factor * value);
  constraints.close();
}

// Force density (body loads, per volume) or traction (surface loads, per area) of every force
// handle at this time: ramp(t) F / measure.
ExternalLoads Handles::loads_at(const double time, const double load_factor) const {
  ExternalLoads loads;
  loads.box = m_box;
  loads.load_factor = load_factor;
  loads.traction_faces = &m_traction_faces;
  loads.tractions = &m_hooks.surface_tractions;
  for (const auto& f : m_forces) {
    Tensor<1, 3> density;
    for (int d = 0; d < 3; ++d) density[d] = ramp(*f.load, time) * f.load->value[d] / f.measure;
    if (f.surface)
      for (const auto& [cell, face] : f.faces)
        loads.faces[{cell->active_cell_index(), face}].push_back(density);
    else
      loads.body.push_back({f.volume_tag, &f.load->box, density});
  }
  return loads;
}

void Handles::record(const double time, const PETScWrappers::MPI::Vector& solution,
                     const PETScWrappers::MPI::Vector& ghosted,
                     const PETScWrappers::MPI::Vector& residual,
                     std::vector<HandleHistory>& histories) const {
  record_dirichlet(solution, residual, histories);
  record_forces(time, ghosted, histories);
}

void Handles::record_dirichlet(const PETScWrappers::MPI::Vector& solution,
                               const PETScWrappers::MPI::Vector& residual,
                               std::vector<HandleHistory>& histories) const {
  for (const auto& d : m_dirichlet) {
    Tensor<1, 3> u_sum, r_sum, count;
    for (const auto dof : d.dofs) {
      if (!m_locally_owned.is_element(dof)) continue;
      const unsigned int c = m_dof_component.at(dof);
      u_sum[c] += solution[dof];
      r_sum[c] -= residual[dof];
      count[c] += 1;
    }
    // Free components: their mean displacement; they carry no reaction.
    for (const auto dof : d.free_dofs) {
      if (!m_locally_owned.is_element(dof)) continue;
      const unsigned int c = m_dof_component.at(dof);
      u_sum[c] += solution[dof];
      count[c] += 1;
    }
    u_sum = Utilities::MPI::sum(u_sum, m_disc.comm);
    r_sum = Utilities::MPI::sum(r_sum, m_disc.comm);
    count = Utilities::MPI::sum(count, m_disc.comm);
    Eigen::Vector3d u_mean, r;
    for (int c = 0; c < 3; ++c) {
      u_mean[c] = count[c] > 0 ? u_sum[c] / count[c] : 0.0;
      r[c] = r_sum[c];
    }
    histories[d.handle].displacement_m.push_back(u_mean);
    histories[d.handle].reaction_force_N.push_back(r);
  }
}

void Handles::record_forces(const double time, const PETScWrappers::MPI::Vector& ghosted,
                            std::vector<HandleHistory>& histories) const {
  const FiniteElement<3>& fe = m_disc.dof_handler.get_fe();
  FEFaceValues<3> fe_face_values(m_disc.mapping, fe, m_disc.face_quadrature,
                                 update_values | update_JxW_values);
  FEValues<3> fe_values(m_disc.mapping, fe, m_disc.quadrature,
                        update_values | update_quadrature_points | update_JxW_values);
  std::vector<Tensor<1, 3>> u_face(m_disc.face_quadrature.size()), u_cell(m_disc.quadrature.size());
  const FEValuesExtractors::Vector u(0);
  for (const auto& f : m_forces) {
    Tensor<1, 3> integral;  // int u dA over the faces, or int u dV over the material in the box
    if (f.surface) {
      for (const auto& [cell, face] : f.faces) {
        fe_face_values.reinit(cell, face);
        fe_face_values[u].get_function_values(ghosted, u_face);
        for (unsigned int q = 0; q < u_face.size(); ++q)
          integral += u_face[q] * fe_face_values.JxW(q);
      }
    } else {
      for (const auto& cell : m_disc.dof_handler.active_cell_iterators()) {
        if (!cell->is_locally_owned()) continue;
        fe_values.reinit(cell);
        fe_values[u].get_function_values(ghosted, u_cell);
        for (unsigned int q = 0; q < u_cell.size(); ++q)
          if (in_load(f, cell, to_eigen(fe_values.quadrature_point(q))))
            integral += u_cell[q] * fe_values.JxW(q);
      }
    }
    integral = Utilities::MPI::sum(integral, m_disc.comm);
    Eigen::Vector3d u_mean;
    for (int c = 0; c < 3; ++c) u_mean[c] = integral[c] / f.measure;
    histories[f.handle].displacement_m.push_back(u_mean);
    histories[f.handle].reaction_force_N.push_back(ramp(*f.load, time) * f.load->value);
  }
}

}  // namespace fem_reference
