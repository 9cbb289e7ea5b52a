#include "fem_reference/orthotropic_problem.hpp"

#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "fem_reference/rigid_body_modes.hpp"
#include "fem_reference/voigt.hpp"

namespace fem_reference {

using namespace dealii;

const HandleHistory& RunResult::handle(const std::string& name) const {
  for (const auto& h : handles)
    if (h.name == name) return h;
  throw std::out_of_range("no handle named '" + name + "'");
}

namespace {

Eigen::Vector3d to_eigen(const Point<3>& p) { return {p[0], p[1], p[2]}; }

// Deterministic pseudo-random number in [-1, 1] from a position, identical on every rank.
double hash_unit(const Point<3>& p, double salt) {
  const double s =
      std::sin(p[0] * 12.9898e3 + p[1] * 78.233e3 + p[2] * 37.719e3 + salt) * 43758.5453;
  return 2.0 * (s - std::floor(s)) - 1.0;
}

// Ramp of a load at pseudo time t. Without any ramp in the scene every load is applied in full
// from the first step.
double ramp(const wood::Load& load, double t) { return load.ramp_factor(t); }

}  // namespace

template <int dim>
OrthotropicProblem<dim>::OrthotropicProblem(const wood::Scene& scene, ProblemSettings settings,
                                            MPI_Comm comm)
    : m_comm(comm),
      m_scene(scene),
      m_settings(std::move(settings)),
      m_pcout(std::cout, m_settings.progress && Utilities::MPI::this_mpi_process(comm) == 0),
      m_triangulation(comm),
      m_fe(FE_Q<dim>(m_settings.degree), dim),
      m_dof_handler(m_triangulation),
      // Gauss with degree+1 points per direction integrates the stiffness of an affine cell
      // exactly, and is the standard choice for FE_Q(degree) (step-8).
      m_quadrature(m_settings.degree + 1),
      m_face_quadrature(m_settings.degree + 1),
      m_solver(comm, m_settings.linear),
      m_matrix_free(m_settings.linear.method == "matrix_free"),
      m_mf_solver(comm, m_settings.linear) {}

template <int dim>
void OrthotropicProblem<dim>::make_grid() {
  if (m_scene.geometry.type == wood::Geometry::Type::mesh) {
    read_gmsh_mesh(m_triangulation, m_scene.geometry.mesh_file, m_scene.file.string());
    m_groups = read_physical_names(m_scene.geometry.mesh_file, m_scene.file.string());
  } else {
    const Eigen::Vector3d size = m_scene.geometry.size;
    const std::vector<unsigned int> reps(m_settings.cells.begin(), m_settings.cells.end());
    const auto& cutouts = m_scene.geometry.cutouts;
    if (cutouts.empty()) {
      // p4est makes every coarse cell a tree of its forest, and the set-up cost grows with the
      // number of trees (38 400 for the benchmark's 150 x 16 x 16). The same mesh is built as
      // a coarse mesh refined globally k times, k the largest with every axis count divisible
      // by 2^k (150 x 16 x 16: 75 x 8 x 8 refined once). The distorted-mesh hook keeps the
      // single-level mesh (its vertex perturbation is defined on the coarse vertices).
      std::vector<unsigned int> coarse = reps;
      unsigned int refinements = 0;
      if (m_settings.interior_distortion == 0)
        while (
            std::all_of(coarse.begin(), coarse.end(), [](unsigned int n) { return n % 2 == 0; })) {
          for (auto& n : coarse) n /= 2;
          ++refinements;
        }
      GridGenerator::subdivided_hyper_rectangle(m_triangulation, coarse, Point<dim>(),
                                                Point<dim>(size[0], size[1], size[2]));
      m_triangulation.refine_global(refinements);
    } else {
      // Cutouts (notches): the cells whose centre lies in a cutout are removed from the serial
      // coarse mesh (GridGenerator::create_triangulation_with_removed_cells), which p4est then
      // distributes (copy_triangulation). Every rank builds the same serial mesh.
      Triangulation<dim> full, cut;
      GridGenerator::subdivided_hyper_rectangle(full, reps, Point<dim>(),
                                                Point<dim>(size[0], size[1], size[2]));
      std::set<typename Triangulation<dim>::active_cell_iterator> removed;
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
          throw wood::SceneError(m_scene.file.string() + ": geometry.cutouts[" + std::to_string(k) +
                                 "]: contains the centre of no cell of the " +
                                 std::to_string(reps[0]) + " x " + std::to_string(reps[1]) + " x " +
                                 std::to_string(reps[2]) +
                                 " mesh, so it would remove nothing; refine the mesh "
                                 "(fem.cells_per_m) until the cells resolve the cutout");
      if (removed.size() == full.n_active_cells())
        throw wood::SceneError(m_scene.file.string() +
                               ": geometry.cutouts: remove every cell of the mesh");
      GridGenerator::create_triangulation_with_removed_cells(full, removed, cut);
      m_triangulation.copy_triangulation(cut);
    }
  }
  // Bounding box over the coarse vertices (every rank holds the whole coarse mesh).
  m_bbox_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  m_bbox_hi = -m_bbox_lo;
  for (const auto& v : m_triangulation.get_vertices()) {
    m_bbox_lo = m_bbox_lo.cwiseMin(to_eigen(v));
    m_bbox_hi = m_bbox_hi.cwiseMax(to_eigen(v));
  }
  m_extent = (m_bbox_hi - m_bbox_lo).maxCoeff();
  if (m_scene.geometry.type == wood::Geometry::Type::mesh) return;
  const Eigen::Vector3d size = m_scene.geometry.size;
  const std::vector<unsigned int> reps(m_settings.cells.begin(), m_settings.cells.end());
  if (m_settings.interior_distortion > 0) {
    double h = std::numeric_limits<double>::max();
    for (int d = 0; d < dim; ++d) h = std::min(h, size[d] / reps[static_cast<std::size_t>(d)]);
    const double a = m_settings.interior_distortion * h;
    const double tol = 1e-12 * size.maxCoeff();
    GridTools::transform(
        [&](const Point<dim>& p) {
          for (int d = 0; d < dim; ++d)
            if (std::abs(p[d]) < tol || std::abs(p[d] - size[d]) < tol) return p;
          Point<dim> q = p;
          for (int d = 0; d < dim; ++d) q[d] += a * hash_unit(p, 17.0 * d);
          return q;
        },
        m_triangulation);
  }
}

template <int dim>
void OrthotropicProblem<dim>::setup_system() {
  m_dof_handler.distribute_dofs(m_fe);
  m_locally_owned = m_dof_handler.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(m_dof_handler, m_locally_relevant);

  m_solution.reinit(m_locally_owned, m_comm);
  m_ghosted.reinit(m_locally_owned, m_locally_relevant, m_comm);
  m_system_rhs.reinit(m_locally_owned, m_comm);
  m_previous_increment.reinit(m_locally_owned, m_comm);

  // Vector component of each DoF, to pick value[c] of prescribed displacements and to sum
  // reactions per direction.
  m_dof_component.clear();
  std::vector<types::global_dof_index> dofs(m_fe.n_dofs_per_cell());
  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (cell->is_artificial()) continue;
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < dofs.size(); ++i)
      m_dof_component.emplace(dofs[i], m_fe.system_to_component_index(i).first);
  }

  collect_handles();
  // The set of constrained DoFs is the same in every step, only the values change, so one
  // sparsity pattern (built with the constraints, as in step-40) serves the whole run.
  make_constraints(0.0, 0.0, false);
  if (m_matrix_free) return;  // no matrix: the memory point of the matrix-free solver
  DynamicSparsityPattern dsp(m_locally_relevant);
  DoFTools::make_sparsity_pattern(m_dof_handler, dsp, m_constraints, false);
  SparsityTools::distribute_sparsity_pattern(dsp, m_locally_owned, m_comm, m_locally_relevant);
  m_system_matrix.reinit(m_locally_owned, m_locally_owned, dsp, m_comm);
}

template <int dim>
void OrthotropicProblem<dim>::setup_quadrature_point_history() {
  const SymmetricTensor<4, dim> C_material =
      stiffness_from_voigt(m_scene.material.elastic.stiffness());
  const wood::Material& mat = m_scene.material;
  const auto& f = mat.strength;
  const bool has_strengths = f.f_t0 > 0 && f.f_c0 > 0 && f.f_t90 > 0 && f.f_c90 > 0 &&
                             f.f_vLR > 0 && f.f_vLT > 0 && f.f_vRT > 0 && mat.fracture.G_f0 > 0 &&
                             mat.fracture.G_f90 > 0;
  m_model = DamageModel{};
  m_model.damage = m_settings.damage.value_or(has_strengths);
  if (m_model.damage && m_matrix_free)
    throw wood::SceneError(m_scene.file.string() +
                           ": fem.linear_solver: \"matrix_free\" is for elastic runs only, and "
                           "the damage model is active (the material has every strength and "
                           "fracture energy); use \"amg\", or set fem.damage to false");
  if (m_model.damage && !has_strengths)
    throw wood::SceneError(m_scene.file.string() +
                           ": material: the damage model needs every strength and fracture energy");
  m_model.strength = f;
  m_model.energy = mat.fracture;
  m_model.S0 = mat.elastic.compliance();
  m_model.C0 = mat.elastic.stiffness();
  m_model.E_L = mat.elastic.E_L;
  m_model.E_R = mat.elastic.E_R;
  m_model.E_T = mat.elastic.E_T;
  m_model.viscosity_s = m_settings.viscosity_s;
  m_model.consistent_tangent = m_settings.consistent_tangent;
  if (m_model.damage && m_model.consistent_tangent && !m_solver.direct())
    throw wood::SceneError(
        m_scene.file.string() +
        ": fem.tangent: \"consistent\" is not symmetric positive definite in "
        "softening and needs the direct solver (preconditioner mumps), not CG + " +
        m_settings.linear.preconditioner);
  m_result.damage = m_model.damage;

  FEValues<dim> fe_values(m_mapping, m_fe, m_quadrature, update_quadrature_points);
  // Largest crack band widths of the damageable points, fibre (along L) and matrix (along R or
  // T), for the snap-back check below.
  double h_fibre_max = 0, h_matrix_max = 0;
  std::vector<unsigned int> cells_in_region(m_settings.elastic_regions.size(), 0);
  // The rank-4 basis transformation is the costly part of this loop (~1e6 points at 1 M DoFs).
  // Fibre fields repeat their frame over whole regions (uniform in every scene so far), so the
  // stiffness of the last frame seen is reused whenever the frame is exactly the same.
  Tensor<2, dim> last_Q;
  SymmetricTensor<4, dim> last_C;
  bool have_last = false;
  bool on_axis = false;  // an arc fibre field evaluated on its axis
  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    m_qp_data.initialize(cell, m_quadrature.size());
    fe_values.reinit(cell);
    const Eigen::Vector3d centre = to_eigen(cell->center());
    bool damageable = true;
    for (std::size_t k = 0; k < m_settings.elastic_regions.size(); ++k)
      if (inside(m_settings.elastic_regions[k], centre)) {
        damageable = false;
        ++cells_in_region[k];
      }
    auto data = m_qp_data.get_data(cell);
    for (unsigned int q = 0; q < m_quadrature.size(); ++q) {
      PointHistory& h = data[q]->committed;
      Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
      try {
        frame = m_scene.fibers.frame_at(to_eigen(fe_values.quadrature_point(q)));
      } catch (const std::domain_error&) {
        on_axis = true;  // reported collectively below, so that no rank waits in a collective
      }
      h.Q = frame_to_tensor(frame);
      if (!have_last || h.Q != last_Q) {
        last_C = rotate_to_world(C_material, h.Q);
        last_Q = h.Q;
        have_last = true;
      }
      h.C_world = last_C;
      h.stress = 0;
      // Crack band widths (constitutive.hpp, PointHistory::width): the spread of the vertices
      // along each material axis.
      for (int a = 0; a < 3; ++a) {
        double lo = std::numeric_limits<double>::max(), hi = -lo;
        for (const unsigned int v : cell->vertex_indices()) {
          const double s_v = frame.col(a).dot(to_eigen(cell->vertex(v)));
          lo = std::min(lo, s_v);
          hi = std::max(hi, s_v);
        }
        h.width[static_cast<std::size_t>(a)] = hi - lo;
      }
      h.damageable = damageable;
      if (damageable) {
        h_fibre_max = std::max(h_fibre_max, h.width[0]);
        h_matrix_max = std::max({h_matrix_max, h.width[1], h.width[2]});
      }
      data[q]->trial = h;
    }
  }
  if (Utilities::MPI::logical_or(on_axis, m_comm))
    throw wood::SceneError(m_scene.file.string() +
                           ": fibers.center: the arc's axis passes through a quadrature point of "
                           "the body, where the radial direction is undefined; move the axis off "
                           "the body");
  // A region that holds no cell centre keeps nothing elastic: a typo, like a support that
  // selects no node.
  for (std::size_t k = 0; k < cells_in_region.size(); ++k)
    if (Utilities::MPI::sum(cells_in_region[k], m_comm) == 0)
      throw wood::SceneError(m_scene.file.string() + ": fem.elastic_regions[" + std::to_string(k) +
                             "]: contains no cell centre of the mesh, so it keeps nothing elastic");
  h_fibre_max = Utilities::MPI::max(h_fibre_max, m_comm);
  h_matrix_max = Utilities::MPI::max(h_matrix_max, m_comm);
  if (m_model.damage) {
    // Linear softening without snap-back of the local law needs eps_f > eps_0, i.e.
    // r_f = 2 G E / (f^2 h) > 1: h < 2 G E / f^2 (twice Hillerborg's characteristic length).
    const double E_90 = std::max(m_model.E_R, m_model.E_T);
    const double h_fibre = 2 * mat.fracture.G_f0 * m_model.E_L / (f.f_t0 * f.f_t0);
    const double h_matrix = 2 * mat.fracture.G_f90 * E_90 / (f.f_t90 * f.f_t90);
    const bool fibre_fails = !(h_fibre_max < h_fibre);
    if (fibre_fails || !(h_matrix_max < h_matrix))
      throw std::runtime_error(
          "crack band: cell width h = " + std::to_string(fibre_fails ? h_fibre_max : h_matrix_max) +
          " m along " + (fibre_fails ? "L" : "R or T") +
          " is too large for snap-back-free softening; need h < 2 G E / f^2 = " +
          std::to_string(fibre_fails ? h_fibre : h_matrix) + " m (" +
          (fibre_fails ? "fibre" : "matrix") + " tension); refine the mesh (fem.cells_per_m)");
  }
}

template <int dim>
bool OrthotropicProblem<dim>::inside(const wood::Box& box, const Eigen::Vector3d& x) const {
  // Tolerance: coordinates of grid nodes carry rounding of order 1e-16 x size; 1e-9 x size keeps
  // a node on a box face inside without reaching the next node (cells are far larger).
  const double tol = 1e-9 * m_extent;
  return (x.array() >= box.lo.array() - tol).all() && (x.array() <= box.hi.array() + tol).all();
}

template <int dim>
PhysicalGroup OrthotropicProblem<dim>::physical_group(const std::string& name,
                                                      const std::string& key) const {
  const auto it = m_groups.find(name);
  if (it != m_groups.end() && (it->second.dim == 2 || it->second.dim == 3)) return it->second;
  std::string known;
  for (const auto& [n, g] : m_groups)
    if (g.dim >= 2) known += (known.empty() ? "" : ", ") + n;
  throw wood::SceneError(m_scene.file.string() + ": " + key + ": no physical surface or volume '" +
                         name + "' in " + m_scene.geometry.mesh_file.string() +
                         " (it has: " + (known.empty() ? "none" : known) + ")");
}

template <int dim>
void OrthotropicProblem<dim>::collect_handles() {
  m_result.handles.clear();
  m_dirichlet.clear();
  m_forces.clear();
  m_hook_dofs.clear();

  for (std::size_t k = 0; k < m_scene.supports.size(); ++k) {
    const wood::Support& s = m_scene.supports[k];
    const bool roller = s.type == wood::Support::Type::roller;
    m_result.handles.push_back(
        {s.name, roller ? HandleHistory::Kind::roller : HandleHistory::Kind::clamp, {}, {}});
    DirichletHandle d;
    d.handle = m_result.handles.size() - 1;
    d.box = s.physical_group.empty() ? &s.box : nullptr;
    if (roller) {
      // n . u = 0 with n along a coordinate axis fixes that component alone. A general normal
      // would need a linear constraint across the components of a node (not done yet).
      Eigen::Index axis = 0;
      if (s.normal.cwiseAbs().maxCoeff(&axis) < 1 - 1e-12)
        throw wood::SceneError(m_scene.file.string() + ": supports[" + std::to_string(k) +
                               "].normal: fem_reference supports roller normals along a "
                               "coordinate axis only");
      d.component = static_cast<int>(axis);
    }
    m_dirichlet.push_back(d);
  }
  for (const auto& l : m_scene.loads) {
    const bool force = l.type == wood::Load::Type::force;
    m_result.handles.push_back(
        {l.name, force ? HandleHistory::Kind::force : HandleHistory::Kind::displacement, {}, {}});
    if (force) {
      ForceHandle f;
      f.handle = m_result.handles.size() - 1;
      f.load = &l;
      m_forces.push_back(f);
    } else {
      DirichletHandle d;
      d.handle = m_result.handles.size() - 1;
      d.load = &l;
      d.box = l.physical_group.empty() ? &l.box : nullptr;
      d.value = l.value;
      m_dirichlet.push_back(d);
    }
  }

  // Physical-group regions: the DoFs of the group's boundary faces (surface) or cells (volume),
  // over locally owned and ghost cells.
  {
    std::size_t n_supports = m_scene.supports.size();
    for (auto& d : m_dirichlet) {
      if (d.box != nullptr) continue;
      const std::size_t i = d.handle;  // supports first, then loads, in scene order
      const std::string& name = i < n_supports ? m_scene.supports[i].physical_group
                                               : m_scene.loads[i - n_supports].physical_group;
      const std::string key = i < n_supports
                                  ? "supports[" + std::to_string(i) + "].physical_group"
                                  : "loads[" + std::to_string(i - n_supports) + "].physical_group";
      const PhysicalGroup g = physical_group(name, key);
      std::vector<types::global_dof_index> cell_dofs(m_fe.n_dofs_per_cell()),
          face_dofs(m_fe.n_dofs_per_face());
      for (const auto& cell : m_dof_handler.active_cell_iterators()) {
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
  // constraints of all its locally relevant DoFs. A DoF inside several boxes belongs to the first
  // handle (supports before loads).
  const Quadrature<dim> support_q(m_fe.get_unit_support_points());
  FEValues<dim> fe_values(m_mapping, m_fe, support_q, update_quadrature_points);
  std::vector<types::global_dof_index> dofs(m_fe.n_dofs_per_cell());
  std::map<types::global_dof_index, int> owner;  // dof -> Dirichlet handle index, -1 = hook
  const double tol = 1e-10 * m_extent;
  const Eigen::Vector3d size = m_scene.geometry.size;  // boundary hook: box geometry only
  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (cell->is_artificial()) continue;
    fe_values.reinit(cell);
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < dofs.size(); ++i) {
      if (owner.count(dofs[i]) != 0) continue;
      const Eigen::Vector3d x = to_eigen(fe_values.quadrature_point(i));
      const unsigned int c = m_fe.system_to_component_index(i).first;
      bool taken = false;
      for (std::size_t k = 0; k < m_dirichlet.size() && !taken; ++k)
        if ((m_dirichlet[k].component < 0 ||
             static_cast<unsigned int>(m_dirichlet[k].component) == c) &&
            (m_dirichlet[k].box != nullptr ? inside(*m_dirichlet[k].box, x)
                                           : m_dirichlet[k].group_dofs.count(dofs[i]) != 0)) {
          m_dirichlet[k].dofs.push_back(dofs[i]);
          owner[dofs[i]] = static_cast<int>(k);
          taken = true;
        }
      if (taken) continue;
      for (const auto& pc : m_settings.point_constraints)
        if (pc.component == c && (pc.point - x).norm() < tol) {
          m_hook_dofs.emplace_back(dofs[i], pc.value);
          owner[dofs[i]] = -1;
          taken = true;
        }
      if (taken || !m_settings.boundary_displacement) continue;
      bool on_boundary = false;
      for (int d = 0; d < dim; ++d)
        on_boundary = on_boundary || std::abs(x[d]) < tol || std::abs(x[d] - size[d]) < tol;
      // Distorted meshes keep their boundary vertices, and the box faces stay planar, so the
      // support point test above is exact for boundary DoFs.
      if (on_boundary) {
        m_hook_dofs.emplace_back(dofs[i], m_settings.boundary_displacement(x)[c]);
        owner[dofs[i]] = -1;
      }
    }
  }

  // Force loads: the material inside the box, measured at the quadrature points that assembly
  // integrates the load at (so the discrete resultant equals the total force exactly); surface
  // loads (test hook) the boundary faces whose centre is inside the box.
  FEValues<dim> fe_q(m_mapping, m_fe, m_quadrature, update_quadrature_points | update_JxW_values);
  for (auto& f : m_forces) {
    f.surface = std::find(m_settings.surface_loads.begin(), m_settings.surface_loads.end(),
                          f.load->name) != m_settings.surface_loads.end();
    int surface_tag = -1;
    if (!f.load->physical_group.empty()) {
      const std::size_t l = f.handle - m_scene.supports.size();
      const PhysicalGroup g =
          physical_group(f.load->physical_group, "loads[" + std::to_string(l) + "].physical_group");
      f.surface = g.dim == 2;
      (g.dim == 2 ? surface_tag : f.volume_tag) = g.tag;
    }
    const auto face_selected = [&](const auto& cell, unsigned int face) {
      return cell->face(face)->at_boundary() &&
             (surface_tag >= 0
                  ? cell->face(face)->boundary_id() == static_cast<types::boundary_id>(surface_tag)
                  : inside(f.load->box, to_eigen(cell->face(face)->center())));
    };
    double measure = 0;
    for (const auto& cell : m_dof_handler.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      if (f.surface) {
        for (const unsigned int face : cell->face_indices())
          if (face_selected(cell, face)) {
            f.faces.emplace_back(cell, face);
            measure += cell->face(face)->measure();
          }
      } else {
        fe_q.reinit(cell);
        for (unsigned int q = 0; q < m_quadrature.size(); ++q)
          if (in_load(f, cell, to_eigen(fe_q.quadrature_point(q)))) measure += fe_q.JxW(q);
      }
    }
    f.measure = Utilities::MPI::sum(measure, m_comm);
    if (!(f.measure > 0))
      throw wood::SceneError(m_scene.file.string() + ": loads: '" + f.load->name +
                             (f.surface ? "': its box contains the centre of no boundary face"
                                        : "': its box contains no quadrature point of the mesh "
                                          "(a force load is a body force over the material in "
                                          "its box; make the box at least one cell thick)"));
  }
  m_traction_faces.clear();
  for (std::size_t k = 0; k < m_settings.surface_tractions.size(); ++k) {
    double area = 0;
    for (const auto& cell : m_dof_handler.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      for (const unsigned int face : cell->face_indices())
        if (cell->face(face)->at_boundary() &&
            inside(m_settings.surface_tractions[k].box, to_eigen(cell->face(face)->center()))) {
          m_traction_faces[cell->active_cell_index()].emplace_back(face, k);
          area += cell->face(face)->measure();
        }
    }
    if (!(Utilities::MPI::sum(area, m_comm) > 0))
      throw std::invalid_argument("surface_tractions[" + std::to_string(k) +
                                  "]: its box contains the centre of no boundary face");
  }
  for (const auto& d : m_dirichlet) {
    const auto n = Utilities::MPI::sum(static_cast<unsigned long long>(d.dofs.size()), m_comm);
    if (n == 0)
      throw wood::SceneError(m_scene.file.string() + ": " +
                             (d.load != nullptr ? "loads: '" : "supports: '") +
                             m_result.handles[d.handle].name +
                             (d.box != nullptr ? "': its box contains no mesh node"
                                               : "': its physical group holds no DoF"));
  }
}

template <int dim>
void OrthotropicProblem<dim>::make_constraints(const double time, const double load_factor,
                                               const bool increment) {
  // Newton on the increment: in the first iteration of a step the constrained DoFs jump from
  // their current values to the targets of the step (inhomogeneous constraints on du); after that
  // du vanishes there. `increment` = false gives the homogeneous version.
  m_constraints.clear();
  m_constraints.reinit(m_locally_relevant);
  const auto constrain = [&](types::global_dof_index dof, double target) {
    m_constraints.add_line(dof);
    if (increment) m_constraints.set_inhomogeneity(dof, target - m_ghosted(dof));
  };
  for (const auto& d : m_dirichlet) {
    const double f = d.load != nullptr ? ramp(*d.load, time) : 0.0;
    for (const auto dof : d.dofs) constrain(dof, f * d.value[m_dof_component.at(dof)]);
  }
  for (const auto& [dof, value] : m_hook_dofs) constrain(dof, load_factor * value);
  m_constraints.close();
}

template <int dim>
void OrthotropicProblem<dim>::assemble_system(const double time, const bool with_matrix,
                                              const AffineConstraints<double>& constraints,
                                              const bool internal_only) {
  if (with_matrix) m_system_matrix = 0;
  m_system_rhs = 0;
  bool any_damage = false;
  double energy = 0;

  FEValues<dim> fe_values(
      m_mapping, m_fe, m_quadrature,
      update_values | update_gradients | update_quadrature_points | update_JxW_values);
  FEFaceValues<dim> fe_face_values(m_mapping, m_fe, m_face_quadrature,
                                   update_values | update_JxW_values);
  FEFaceValues<dim> fe_face_points(m_mapping, m_fe, m_face_quadrature,
                                   update_values | update_quadrature_points | update_JxW_values);
  const unsigned int n_dofs = m_fe.n_dofs_per_cell();
  const unsigned int n_q = m_quadrature.size();
  const FEValuesExtractors::Vector u(0);

  FullMatrix<double> cell_matrix(n_dofs, n_dofs);
  Vector<double> cell_rhs(n_dofs);
  std::vector<types::global_dof_index> dofs(n_dofs);
  std::vector<SymmetricTensor<2, dim>> strains(n_q);

  // The element is FESystem(FE_Q, dim): DoF i is component c_i of scalar shape function a_i, so
  // eps(N_i) = sym(e_c (x) grad phi_a) and, with the minor symmetries of C,
  //   K_ij = int grad phi_a . C^(c_i c_j) grad phi_b dV,  C^(cd)_kl = C_ckdl,
  //   eps(N_i) : sigma = (sigma grad phi_a)_c,
  // which costs 3 multiply-adds per (i, j, q) against ~3 x 6 for the contraction of two
  // symmetric tensors, and 9 per (b, c, d, q) for the products C^(cd) grad phi_b.
  const unsigned int n_scalar = m_fe.base_element(0).n_dofs_per_cell();
  std::vector<unsigned int> comp_of(n_dofs), scalar_of(n_dofs), system_of(n_scalar);
  for (unsigned int i = 0; i < n_dofs; ++i) {
    comp_of[i] = m_fe.system_to_component_index(i).first;
    scalar_of[i] = m_fe.system_to_component_index(i).second;
  }
  for (unsigned int a = 0; a < n_scalar; ++a) system_of[a] = m_fe.component_to_system_index(0, a);
  std::vector<Tensor<1, dim>> grad(n_scalar);
  std::vector<double> phi(n_scalar);
  std::vector<Tensor<1, dim>> C_grad(dim * dim * n_scalar);  // [(c dim + d) n_scalar + b]

  // Dead body force rho g, present in full from the first step (it is not ramped).
  Tensor<1, dim> body_force;
  if (!internal_only)
    for (int d = 0; d < dim; ++d) body_force[d] = m_scene.material.density * m_scene.gravity[d];

  // Force density (body loads, per volume) or traction (surface hook, per area) of every force
  // handle at this time: ramp(t) F / measure.
  std::map<const ForceHandle*, Tensor<1, dim>> traction;
  std::vector<std::pair<const ForceHandle*, Tensor<1, dim>>> body_loads;
  for (const auto& f : m_forces) {
    Tensor<1, dim> density;
    for (int d = 0; d < dim; ++d) density[d] = ramp(*f.load, time) * f.load->value[d] / f.measure;
    if (f.surface)
      traction[&f] = density;
    else if (!internal_only)
      body_loads.emplace_back(&f, density);
  }
  std::map<std::pair<unsigned int, unsigned int>, std::vector<const ForceHandle*>> faces_loaded;
  for (const auto& f : m_forces)
    for (const auto& [cell, face] : internal_only ? decltype(f.faces){} : f.faces)
      faces_loaded[{cell->active_cell_index(), face}].push_back(&f);

  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell_matrix = 0;
    cell_rhs = 0;
    fe_values[u].get_function_symmetric_gradients(m_ghosted, strains);
    auto data = m_qp_data.get_data(cell);
    for (unsigned int q = 0; q < n_q; ++q) {
      const ConstitutiveResponse r =
          evaluate(m_model, strains[q], data[q]->committed, data[q]->trial, m_dt, with_matrix);
      if (with_matrix && data[q]->trial.damaged()) any_damage = true;
      if (internal_only) energy += 0.5 * (r.stress * strains[q]) * fe_values.JxW(q);
      const double JxW = fe_values.JxW(q);
      Tensor<1, dim> b = body_force;
      if (!body_loads.empty()) {
        const Eigen::Vector3d x = to_eigen(fe_values.quadrature_point(q));
        for (const auto& [f, density] : body_loads)
          if (in_load(*f, cell, x)) b += density;
      }
      for (unsigned int a = 0; a < n_scalar; ++a) {
        grad[a] = fe_values.shape_grad(system_of[a], q);
        phi[a] = fe_values.shape_value(system_of[a], q);
      }
      const Tensor<2, dim> sigma = r.stress;
      for (unsigned int i = 0; i < n_dofs; ++i) {
        // Residual = external - internal force.
        const unsigned int c = comp_of[i], a = scalar_of[i];
        cell_rhs(i) += (phi[a] * b[c] - sigma[c] * grad[a]) * JxW;
      }
      if (!with_matrix) continue;
      for (unsigned int c = 0; c < dim; ++c)
        for (unsigned int d = 0; d < dim; ++d) {
          Tensor<2, dim> C_cd;  // C_ckdl JxW
          for (unsigned int k = 0; k < dim; ++k)
            for (unsigned int l = 0; l < dim; ++l) C_cd[k][l] = r.tangent[c][k][d][l] * JxW;
          Tensor<1, dim>* out = &C_grad[(c * dim + d) * n_scalar];
          for (unsigned int bb = 0; bb < n_scalar; ++bb) out[bb] = C_cd * grad[bb];
        }
      for (unsigned int i = 0; i < n_dofs; ++i) {
        const Tensor<1, dim>& g = grad[scalar_of[i]];
        const Tensor<1, dim>* row = &C_grad[comp_of[i] * dim * n_scalar];
        // The secant tangent has the major symmetry (lower triangle, mirrored below); the
        // consistent one does not (full matrix).
        const unsigned int j_end = m_model.consistent_tangent ? n_dofs : i + 1;
        for (unsigned int j = 0; j < j_end; ++j)
          cell_matrix(i, j) += g * row[comp_of[j] * n_scalar + scalar_of[j]];
      }
    }
    if (with_matrix && !m_model.consistent_tangent)
      for (unsigned int i = 0; i < n_dofs; ++i)
        for (unsigned int j = i + 1; j < n_dofs; ++j) cell_matrix(i, j) = cell_matrix(j, i);

    for (const unsigned int face : cell->face_indices()) {
      const auto it = faces_loaded.find({cell->active_cell_index(), face});
      if (it == faces_loaded.end()) continue;
      fe_face_values.reinit(cell, face);
      for (const ForceHandle* f : it->second)
        for (unsigned int q = 0; q < m_face_quadrature.size(); ++q)
          for (unsigned int i = 0; i < n_dofs; ++i)
            cell_rhs(i) += fe_face_values[u].value(i, q) * traction[f] * fe_face_values.JxW(q);
    }

    if (!internal_only && m_load_factor != 0)
      if (const auto it = m_traction_faces.find(cell->active_cell_index());
          it != m_traction_faces.end())
        for (const auto& [face, k] : it->second) {
          fe_face_points.reinit(cell, face);
          for (unsigned int q = 0; q < m_face_quadrature.size(); ++q) {
            const Eigen::Vector3d t =
                m_load_factor * m_settings.surface_tractions[k].traction(
                                    to_eigen(fe_face_points.quadrature_point(q)));
            const Tensor<1, dim> traction_q({t[0], t[1], t[2]});
            for (unsigned int i = 0; i < n_dofs; ++i)
              cell_rhs(i) += fe_face_points[u].value(i, q) * traction_q * fe_face_points.JxW(q);
          }
        }

    cell->get_dof_indices(dofs);
    if (with_matrix)
      constraints.distribute_local_to_global(cell_matrix, cell_rhs, dofs, m_system_matrix,
                                             m_system_rhs);
    else
      constraints.distribute_local_to_global(cell_rhs, dofs, m_system_rhs);
  }
  if (with_matrix) m_system_matrix.compress(VectorOperation::add);
  m_system_rhs.compress(VectorOperation::add);
  if (with_matrix) m_any_damage = Utilities::MPI::logical_or(any_damage, m_comm);
  if (internal_only) m_energy = Utilities::MPI::sum(energy, m_comm);
}

template <int dim>
std::vector<PETScWrappers::MPI::Vector> OrthotropicProblem<dim>::rigid_body_modes() const {
  // Translations and the three infinitesimal rotations about the box centre.
  const Eigen::Vector3d c = 0.5 * (m_bbox_lo + m_bbox_hi);
  return fem_reference::rigid_body_modes(m_mapping, m_dof_handler, Point<3>(c[0], c[1], c[2]),
                                         m_comm);
}

template <int dim>
void OrthotropicProblem<dim>::setup_matrix_free() {
  // The stiffness of the assembled path at any point: the material's rotated by the fibre frame
  // there (setup_quadrature_point_history), reused while the frame repeats (uniform fibres).
  const SymmetricTensor<4, dim> C_material =
      stiffness_from_voigt(m_scene.material.elastic.stiffness());
  StiffnessField stiffness = [this, C_material, last_Q = Tensor<2, dim>(),
                              last_C = SymmetricTensor<4, dim>(),
                              have_last = false](const Point<dim>& x) mutable {
    Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
    try {
      frame = m_scene.fibers.frame_at(to_eigen(x));
    } catch (const std::domain_error&) {
      // On an arc's axis: refused in setup_quadrature_point_history for the quadrature points
      // of the problem; a Q1-level point there keeps the identity frame.
    }
    const Tensor<2, dim> Q = frame_to_tensor(frame);
    if (!have_last || Q != last_Q) {
      last_C = rotate_to_world(C_material, Q);
      last_Q = Q;
      have_last = true;
    }
    return last_C;
  };
  const Eigen::Vector3d c = 0.5 * (m_bbox_lo + m_bbox_hi);
  const MatrixFreeSetup s = m_mf_solver.setup(m_mapping, m_dof_handler, m_constraints, stiffness,
                                              Point<dim>(c[0], c[1], c[2]));
  m_result.operator_setup_s += s.operator_s;
  m_result.amg_setup_s += s.preconditioner_s;
  m_pcout << "  matrix-free: " << (s.uniform_stiffness ? "uniform" : "per-point")
          << " stiffness, Q1 coarse level " << s.coarse_dofs << " DoFs\n";
}

template <int dim>
bool OrthotropicProblem<dim>::solve_load_step(const unsigned int step, const double time,
                                              const double load_factor, StepRecord& record) {
  (void)step;
  double reference = 0, relative = 0;
  const PETScWrappers::MPI::Vector start = m_solution;
  // A failed attempt (too many iterations, divergence, CG failure) restores the start of the
  // step; the committed history was never touched, so the step can be retried smaller.
  const auto fail = [&]() {
    m_solution = start;
    m_ghosted = m_solution;
    return false;
  };
  for (unsigned int it = 0;; ++it) {
    Timer assembly_timer(m_comm, true);
    make_constraints(time, load_factor, it == 0);
    if (m_matrix_free && it == 0) {
      // No matrix to lift the jump of the prescribed values into the right-hand side with: the
      // jump goes into the iterate instead, and the rest is solved for with du = 0 there (the
      // same increment for the linear elastic tangent, the only one this solver takes).
      PETScWrappers::MPI::Vector jump(m_locally_owned, m_comm);
      m_constraints.distribute(jump);
      m_solution += jump;
      m_ghosted = m_solution;
      make_constraints(time, load_factor, false);
    }
    // The first iteration always needs the tangent; later ones first check the residual.
    assemble_system(time, it == 0 && !m_matrix_free, m_constraints);
    m_result.assembly_s += assembly_timer.wall_time();
    const double norm = m_system_rhs.l2_norm();
    if (it == 0) reference = norm;
    relative = reference > 0 ? norm / reference : 0.0;
    // A step that adds no load (loads past the end of their ramp) is in equilibrium already:
    // its residual is the previous step's, small against the loads seen so far.
    if (it == 0 && norm <= m_settings.newton_tolerance * m_residual_scale) {
      relative = m_residual_scale > 0 ? norm / m_residual_scale : 0.0;
      break;
    }
    if (it == 0) m_residual_scale = std::max(m_residual_scale, norm);
    // For it = 0 the right-hand side holds the lifted increment of the prescribed DoFs and the
    // unbalanced loads; afterwards it is the free residual alone, since du = 0 is prescribed.
    if (it > 0 && (norm <= m_settings.newton_tolerance * reference || reference == 0)) break;
    const unsigned int max_iterations = m_model.consistent_tangent
                                            ? m_settings.max_newton_iterations_consistent
                                            : m_settings.max_newton_iterations;
    if (it >= max_iterations || !std::isfinite(norm) || (it > 0 && norm > 1e6 * reference)) {
      m_pcout << "  step at load factor " << load_factor << ": Newton stopped after " << it
              << " iterations, relative residual " << relative << '\n';
      return fail();
    }
    if (it > 0 && !m_matrix_free) {
      Timer tangent_timer(m_comm, true);
      assemble_system(time, true, m_constraints);
      m_result.assembly_s += tangent_timer.wall_time();
    }
    // The AMG hierarchy is rebuilt whenever the secant tangent may have changed (any damage).
    if (m_matrix_free) {
      if (!m_mf_solver.is_set_up()) setup_matrix_free();
    } else if (!m_solver.is_set_up() || m_any_damage) {
      if (m_near_null_space.empty() && m_solver.uses_near_null_space())
        m_near_null_space = rigid_body_modes();
      m_result.amg_setup_s += m_solver.setup(m_system_matrix, m_near_null_space);
    }
    PETScWrappers::MPI::Vector du(m_locally_owned, m_comm);
    // Predictor: the first increment of a step starts CG from the previous step's increment,
    // which equal load steps on a linear problem make exact (CG then stops at once).
    if (it == 0) {
      du = m_previous_increment;
      PETScWrappers::MPI::Vector r(m_locally_owned, m_comm);
      double r_norm = 0;
      if (m_matrix_free) {
        m_constraints.set_zero(du);  // the jump is in the iterate already
        m_mf_solver.vmult(r, du);
        r -= m_system_rhs;
        r_norm = r.l2_norm();
      } else {
        r_norm = m_system_matrix.residual(r, du, m_system_rhs);
      }
      if (r_norm > m_system_rhs.l2_norm()) du = 0;
    }
    LinearSolveInfo info;
    try {
      info = m_matrix_free ? m_mf_solver.solve(du, m_system_rhs) : m_solver.solve(du, m_system_rhs);
    } catch (const std::exception& e) {
      m_pcout << "  step at load factor " << load_factor << ": CG failed\n";
      return fail();
    }
    m_result.cg_solve_s += info.solve_s;
    m_constraints.distribute(du);
    m_solution += du;
    m_ghosted = m_solution;
    ++record.newton_iterations;
    record.linear_iterations += info.iterations;
  }
  record.residual = relative;
  m_previous_increment = m_solution;
  m_previous_increment -= start;
  return true;
}

template <int dim>
void OrthotropicProblem<dim>::commit_history() {
  // The step converged: its trial history (from the last evaluation, at the converged state)
  // becomes the committed one.
  for (const auto& cell : m_triangulation.active_cell_iterators())
    if (cell->is_locally_owned())
      for (auto& d : m_qp_data.get_data(cell)) d->committed = d->trial;
}

template <int dim>
void OrthotropicProblem<dim>::record_handles(const double time, StepRecord& record) {
  // Energy balance first (internal forces alone): W += (f_n + f_n+1)/2 . (u_n+1 - u_n).
  {
    AffineConstraints<double> none;
    none.reinit(m_locally_relevant);
    none.close();
    assemble_system(time, false, none, true);  // rhs = -f_int, m_energy = Psi
    PETScWrappers::MPI::Vector f_int = m_system_rhs;
    f_int *= -1.0;
    if (!m_work_started) {
      m_work_started = true;
      m_f_int_prev.reinit(m_locally_owned, m_comm);
      m_u_prev.reinit(m_locally_owned, m_comm);
      m_work = 0;
    }
    PETScWrappers::MPI::Vector du = m_solution, f_mean = f_int;
    du -= m_u_prev;
    f_mean += m_f_int_prev;
    m_work += 0.5 * (f_mean * du);
    m_f_int_prev = f_int;
    m_u_prev = m_solution;
    record.external_work_J = m_work;
    record.elastic_energy_J = m_energy;
    record.dissipated_energy_J = m_work - m_energy;
    double dmax = 0;
    for (const auto& cell : m_triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const auto& d : m_qp_data.get_data(cell))
          for (const double v : d->committed.d) dmax = std::max(dmax, v);
    record.max_damage = Utilities::MPI::max(dmax, m_comm);
    if (m_settings.record_field_statistics) record.stats = field_statistics();
  }
  // Internal minus external force, assembled without constraints: zero at free DoFs (to the
  // Newton tolerance), the support reaction at constrained ones.
  AffineConstraints<double> none;
  none.reinit(m_locally_relevant);
  none.close();
  assemble_system(time, false, none);  // rhs = f_ext - f_int

  const auto& component = m_dof_component;
  for (const auto& d : m_dirichlet) {
    Tensor<1, dim> u_sum, r_sum, count;
    for (const auto dof : d.dofs) {
      if (!m_locally_owned.is_element(dof)) continue;
      const unsigned int c = component.at(dof);
      u_sum[c] += m_solution[dof];
      r_sum[c] -= m_system_rhs[dof];
      count[c] += 1;
    }
    u_sum = Utilities::MPI::sum(u_sum, m_comm);
    r_sum = Utilities::MPI::sum(r_sum, m_comm);
    count = Utilities::MPI::sum(count, m_comm);
    Eigen::Vector3d u_mean, r;
    for (int c = 0; c < dim; ++c) {
      u_mean[c] = count[c] > 0 ? u_sum[c] / count[c] : 0.0;
      r[c] = r_sum[c];
    }
    m_result.handles[d.handle].displacement_m.push_back(u_mean);
    m_result.handles[d.handle].reaction_force_N.push_back(r);
  }
  FEFaceValues<dim> fe_face_values(m_mapping, m_fe, m_face_quadrature,
                                   update_values | update_JxW_values);
  FEValues<dim> fe_values(m_mapping, m_fe, m_quadrature,
                          update_values | update_quadrature_points | update_JxW_values);
  std::vector<Tensor<1, dim>> u_face(m_face_quadrature.size()), u_cell(m_quadrature.size());
  const FEValuesExtractors::Vector u(0);
  for (const auto& f : m_forces) {
    Tensor<1, dim> integral;  // int u dA over the faces, or int u dV over the material in the box
    if (f.surface) {
      for (const auto& [cell, face] : f.faces) {
        fe_face_values.reinit(cell, face);
        fe_face_values[u].get_function_values(m_ghosted, u_face);
        for (unsigned int q = 0; q < u_face.size(); ++q)
          integral += u_face[q] * fe_face_values.JxW(q);
      }
    } else {
      for (const auto& cell : m_dof_handler.active_cell_iterators()) {
        if (!cell->is_locally_owned()) continue;
        fe_values.reinit(cell);
        fe_values[u].get_function_values(m_ghosted, u_cell);
        for (unsigned int q = 0; q < u_cell.size(); ++q)
          if (in_load(f, cell, to_eigen(fe_values.quadrature_point(q))))
            integral += u_cell[q] * fe_values.JxW(q);
      }
    }
    integral = Utilities::MPI::sum(integral, m_comm);
    Eigen::Vector3d u_mean;
    for (int c = 0; c < dim; ++c) u_mean[c] = integral[c] / f.measure;
    m_result.handles[f.handle].displacement_m.push_back(u_mean);
    m_result.handles[f.handle].reaction_force_N.push_back(ramp(*f.load, time) * f.load->value);
  }
}

template <int dim>
void OrthotropicProblem<dim>::output_results(const unsigned int step, const double time) {
  if (m_settings.output_dir.empty()) return;
  DataOut<dim> data_out;
  data_out.attach_dof_handler(m_dof_handler);
  const std::vector<std::string> names(dim, "displacement");
  const std::vector<DataComponentInterpretation::DataComponentInterpretation> interpretation(
      dim, DataComponentInterpretation::component_is_part_of_vector);
  data_out.add_data_vector(m_ghosted, names, DataOut<dim>::type_dof_data, interpretation);

  // Cell averages of the stress in the material frame (L, R, T).
  static constexpr const char* stress_names[6] = {"sigma_LL", "sigma_RR", "sigma_TT",
                                                  "sigma_RT", "sigma_LT", "sigma_LR"};
  std::vector<Vector<float>> stress(6, Vector<float>(m_triangulation.n_active_cells()));
  // Damage per mode (cell mean) and the failed mode: the mode with the largest damage at any
  // point of the cell, 0 ft, 1 fc, 2 mt, 3 mc, -1 none.
  std::vector<Vector<float>> damage(4, Vector<float>(m_triangulation.n_active_cells()));
  Vector<float> failed_mode(m_triangulation.n_active_cells());
  Vector<float> subdomain(m_triangulation.n_active_cells());
  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    subdomain(cell->active_cell_index()) = static_cast<float>(cell->subdomain_id());
    const auto data = m_qp_data.get_data(cell);
    SymmetricTensor<2, dim> mean;
    for (const auto& d : data) mean += to_material_frame(d->committed.stress, d->committed.Q);
    mean /= static_cast<double>(data.size());
    double largest = 0;
    int mode = -1;
    for (const auto& d : data)
      for (int m = 0; m < 4; ++m) {
        damage[m](cell->active_cell_index()) +=
            static_cast<float>(d->committed.d[m] / static_cast<double>(data.size()));
        if (d->committed.d[m] > largest) {
          largest = d->committed.d[m];
          mode = m;
        }
      }
    failed_mode(cell->active_cell_index()) = static_cast<float>(mode);
    const wood::Vector6d v = stress_to_voigt(mean);
    for (unsigned int k = 0; k < 6; ++k)
      stress[k](cell->active_cell_index()) = static_cast<float>(v(k));
  }
  for (unsigned int k = 0; k < 6; ++k)
    data_out.add_data_vector(stress[k], stress_names[k], DataOut<dim>::type_cell_data);
  for (unsigned int m = 0; m < 4; ++m)
    data_out.add_data_vector(damage[m], mode_names[m], DataOut<dim>::type_cell_data);
  data_out.add_data_vector(failed_mode, "failed_mode", DataOut<dim>::type_cell_data);
  data_out.add_data_vector(subdomain, "subdomain", DataOut<dim>::type_cell_data);

  DataOutBase::VtkFlags flags;
  flags.time = time;
  flags.cycle = step;
  flags.compression_level = DataOutBase::VtkFlags::ZlibCompressionLevel::best_speed;
  data_out.set_flags(flags);
  data_out.build_patches(m_mapping, m_settings.degree);
  const std::string pvtu = data_out.write_vtu_with_pvtu_record(m_settings.output_dir.string() + "/",
                                                               "solution", step, m_comm, 4);
  m_times_and_names.emplace_back(time, pvtu);
  if (Utilities::MPI::this_mpi_process(m_comm) == 0) {
    std::ofstream pvd(m_settings.output_dir / "series.pvd");
    DataOutBase::write_pvd_record(pvd, m_times_and_names);
  }
}

template <int dim>
RunResult OrthotropicProblem<dim>::run() {
  Timer wall(m_comm, true);
  m_result = RunResult{};
  make_grid();
  setup_system();
  setup_quadrature_point_history();
  m_result.setup_s = wall.wall_time();
  m_result.dofs = m_dof_handler.n_dofs();
  m_result.cells = m_triangulation.n_global_active_cells();
  m_result.ranks = Utilities::MPI::n_mpi_processes(m_comm);
  m_result.load_steps = m_settings.load_steps;

  // Pseudo time: the load steps divide the longest load ramp of the scene (quasi-statics has no
  // use for the hold phase after it). Without ramps every load is applied in full at step 1.
  double t_end = 0;
  for (const auto& l : m_scene.loads) t_end = std::max(t_end, l.ramp_s);
  if (t_end == 0) t_end = 1;

  m_solution = 0;
  m_ghosted = m_solution;
  m_residual_scale = 0;
  m_work_started = false;
  m_dt = 0;
  StepRecord initial;
  m_load_factor = 0;
  record_handles(0.0, initial);
  m_result.steps.push_back(initial);
  output_results(0, 0.0);

  // Adaptive load stepping on the load factor lambda in [0, 1]: nominal step 1/load_steps; a
  // failed Newton iteration halves the step, down to min_step_fraction of the nominal, below
  // which the run stops with the last converged state; an easy step (few iterations) lets the
  // next one double again, up to the nominal.
  const double nominal = 1.0 / m_settings.load_steps;
  double lambda = 0, dlambda = nominal;
  unsigned int step = 0;
  while (lambda < 1 - 1e-12) {
    dlambda = std::min(dlambda, 1 - lambda);
    const double load_factor = lambda + dlambda;
    const double time = load_factor * t_end;
    m_dt = dlambda * t_end;
    StepRecord record;
    record.time_s = time;
    record.load_factor = load_factor;
    m_load_factor = load_factor;
    bool converged = solve_load_step(step + 1, time, load_factor, record);
    if (!converged && m_model.consistent_tangent) {
      // Retry the same step once with the secant tangent (ProblemSettings::consistent_tangent).
      m_pcout << "  retrying with the secant tangent\n";
      m_model.consistent_tangent = false;
      converged = solve_load_step(step + 1, time, load_factor, record);
      m_model.consistent_tangent = true;
      ++m_result.secant_retries;
    }
    if (!converged) {
      m_result.newton_iterations += record.newton_iterations;
      m_result.linear_iterations += record.linear_iterations;
      ++m_result.cutbacks;
      dlambda *= 0.5;
      if (dlambda < m_settings.min_step_fraction * nominal) {
        m_result.stopped = true;
        m_result.stop_message = "load step below " + std::to_string(m_settings.min_step_fraction) +
                                " of the nominal at load factor " + std::to_string(lambda) +
                                ": cannot go on; last converged state written";
        m_pcout << "fem_reference: " << m_result.stop_message << '\n';
        break;
      }
      continue;
    }
    commit_history();
    ++step;
    lambda = load_factor;
    m_result.newton_iterations += record.newton_iterations;
    m_result.linear_iterations += record.linear_iterations;
    record_handles(time, record);
    m_result.steps.push_back(record);
    output_results(step, time);
    m_pcout << "  step " << step << ": load factor " << load_factor << ", "
            << record.newton_iterations << " Newton its, max damage " << record.max_damage
            << ", dissipated " << record.dissipated_energy_J << " J, " << wall.wall_time() << " s"
            << std::endl;
    if (record.newton_iterations <= m_settings.easy_newton_iterations)
      dlambda = std::min(2 * dlambda, nominal);
  }
  m_result.load_steps = step;
  m_result.fractured = m_result.steps.back().max_damage >= 0.99;
  m_result.wall_time_s = wall.wall_time();
  return m_result;
}

template <int dim>
FieldStatistics OrthotropicProblem<dim>::field_statistics() const {
  FEValues<dim> fe_values(m_mapping, m_fe, m_quadrature, update_gradients | update_JxW_values);
  std::vector<SymmetricTensor<2, dim>> strains(m_quadrature.size());
  const FEValuesExtractors::Vector u(0);
  FieldStatistics s;
  const auto sweep = [&](auto&& visit) {
    for (const auto& cell : m_dof_handler.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      fe_values.reinit(cell);
      fe_values[u].get_function_symmetric_gradients(m_ghosted, strains);
      const auto data = m_qp_data.get_data(cell);
      for (unsigned int q = 0; q < strains.size(); ++q)
        visit(strains[q], data[q]->committed.stress, fe_values.JxW(q));
    }
  };
  sweep([&](const auto& eps, const auto& sig, double JxW) {
    s.mean_strain += JxW * eps;
    s.mean_stress += JxW * sig;
    s.volume += JxW;
  });
  s.volume = Utilities::MPI::sum(s.volume, m_comm);
  s.mean_strain = Utilities::MPI::sum(s.mean_strain, m_comm) / s.volume;
  s.mean_stress = Utilities::MPI::sum(s.mean_stress, m_comm) / s.volume;
  sweep([&](const auto& eps, const auto& sig, double) {
    s.max_strain_deviation = std::max(s.max_strain_deviation, (eps - s.mean_strain).norm());
    s.max_stress_deviation = std::max(s.max_stress_deviation, (sig - s.mean_stress).norm());
  });
  s.max_strain_deviation =
      Utilities::MPI::max(s.max_strain_deviation, m_comm) / s.mean_strain.norm();
  s.max_stress_deviation =
      Utilities::MPI::max(s.max_stress_deviation, m_comm) / s.mean_stress.norm();
  return s;
}

template <int dim>
DisplacementError OrthotropicProblem<dim>::displacement_error(
    const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& exact) const {
  const Quadrature<dim> support_q(m_fe.get_unit_support_points());
  FEValues<dim> at_nodes(m_mapping, m_fe, support_q, update_quadrature_points);
  const QGauss<dim> fine(m_settings.degree + 3);
  FEValues<dim> fe_values(m_mapping, m_fe, fine,
                          update_values | update_quadrature_points | update_JxW_values);
  std::vector<types::global_dof_index> dofs(m_fe.n_dofs_per_cell());
  std::vector<Tensor<1, dim>> u_q(fine.size());
  double max_err = 0, max_u = 0, err2 = 0, norm2 = 0;
  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    at_nodes.reinit(cell);
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < dofs.size(); ++i) {
      const double ue =
          exact(to_eigen(at_nodes.quadrature_point(i)))[m_fe.system_to_component_index(i).first];
      max_err = std::max(max_err, std::abs(m_ghosted(dofs[i]) - ue));
      max_u = std::max(max_u, std::abs(ue));
    }
    fe_values.reinit(cell);
    fe_values[FEValuesExtractors::Vector(0)].get_function_values(m_ghosted, u_q);
    for (unsigned int q = 0; q < fine.size(); ++q) {
      const Eigen::Vector3d ue = exact(to_eigen(fe_values.quadrature_point(q)));
      for (int c = 0; c < dim; ++c) {
        err2 += std::pow(u_q[q][c] - ue[c], 2) * fe_values.JxW(q);
        norm2 += ue[c] * ue[c] * fe_values.JxW(q);
      }
    }
  }
  DisplacementError e;
  e.max_nodal = Utilities::MPI::max(max_err, m_comm) / Utilities::MPI::max(max_u, m_comm);
  e.l2_relative = std::sqrt(Utilities::MPI::sum(err2, m_comm) / Utilities::MPI::sum(norm2, m_comm));
  return e;
}

template <int dim>
Eigen::Matrix3d OrthotropicProblem<dim>::mean_displacement_gradient(const wood::Box& box) const {
  FEValues<dim> fe_values(m_mapping, m_fe, m_quadrature,
                          update_gradients | update_quadrature_points | update_JxW_values);
  std::vector<Tensor<2, dim>> grads(m_quadrature.size());
  Tensor<2, dim> sum;
  double volume = 0;
  for (const auto& cell : m_dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    fe_values[FEValuesExtractors::Vector(0)].get_function_gradients(m_ghosted, grads);
    for (unsigned int q = 0; q < grads.size(); ++q)
      if (inside(box, to_eigen(fe_values.quadrature_point(q)))) {
        sum += grads[q] * fe_values.JxW(q);
        volume += fe_values.JxW(q);
      }
  }
  sum = Utilities::MPI::sum(sum, m_comm);
  volume = Utilities::MPI::sum(volume, m_comm);
  if (!(volume > 0)) throw std::invalid_argument("mean_displacement_gradient: empty box");
  Eigen::Matrix3d g;
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j) g(i, j) = sum[i][j] / volume;
  return g;
}

template class OrthotropicProblem<3>;

}  // namespace fem_reference
