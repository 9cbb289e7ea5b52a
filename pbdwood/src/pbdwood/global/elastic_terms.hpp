#pragma once
// The model's elastic energy U as a function of all positions and orientations, its exact
// gradient, and a Gauss-Newton Hessian product, for the global solver (global/newton_solver.hpp).
//
// U is the sum of the compliance energies the Gauss-Seidel kernels project, term for term:
//  - stretch-shear, 1/2 C^T alpha^-1 C with C = R(q_e)^T (x1 - x0) / l - e3 (constraints/cosserat);
//  - bend-twist, C = Im(conj(q0) q1) - Im(Omega0);
//  - particle-edge coupling, C = 2 Im(q_p r0 conj(q_e));
//  - shape matching, 1/2 sum_i m_i sum_a kappa_a (C_i)_a^2 + 1/2 sum_i I_i kappa_q |theta_i|^2
//    with C_i = Q^T (x_i - c - R r_i), Q = R Q0, theta_i = 2 Im(R conj(q_i))
//    (constraints/shape_matching.hpp), where R is the polar rotation of the group's moment matrix
//    A = sum m x r^T + sum (m a^2 / 5) R(q_i) (Müller and Chentanez 2011, eq. 8-9).
// R is a function of the state, so the gradient includes dR: with A = R S, a change dA turns R
// by dw = R (tr(S) 1 - S)^-1 vee(R^T dA - dA^T R) (the derivative of the polar decomposition;
// e.g. Chao et al. 2010, "A simple geometric model for elastic deformations", appendix).
//
// Derivatives are taken for world-frame rotation increments q <- exp(theta) q (global/dofs.hpp).
// The gradient is exact. The Hessian product is J^T W J (Gauss-Newton: the terms C d2C/dx2,
// second order in the strain, are left out), with member-to-group relative rotations taken as
// small in the shape-matching Jacobian (also second order); it is symmetric positive
// semidefinite, so CG applies. Newton's answer depends only on the gradient.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "pbdwood/model/model.hpp"

namespace pbdwood {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// What the gradient and Hessian products need of each group at the current state.
struct GroupLinearisation {
  Eigen::Matrix3Xd centroid;  ///< 3xG current mass centre c [m]
  /// What the Hessian product folds per group, in world axes.
  struct Frame {
    Eigen::Matrix3d R;  ///< the group's rotation
    Eigen::Matrix3d K;  ///< Q diag(kappa) Q^T [1/s^2]
    /// R T^-1 R^T, T^-1 = (tr(S) 1 - S)^-1, S = R^T A [1/(kg m^2)]
    Eigen::Matrix3d t_inv_world;
    double kappa_q = 0;   ///< orientation goal stiffness, mean(kappa) [1/s^2]
    double inv_mass = 0;  ///< 1 / sum of the members' masses [1/kg]
  };
  std::vector<Frame> frames;  ///< G
  Eigen::VectorXd inertia;    ///< N: particle moments of inertia 2/5 m a^2 [kg m^2]
  std::vector<int> order;     ///< the groups in spatial order, for the sweeps
  /// Per-thread outputs of the group sweeps beyond the first thread's (scratch).
  mutable std::vector<Eigen::VectorXd> thread_out;
};

/// Sets every groups.rotation[g] to the polar rotation of its moment matrix (warm-started
/// extraction, then Newton steps to |skew(R^T A)| ~ 1e-14 |A|), and fills `lin`.
void linearise_groups(Model& m, GroupLinearisation& lin, bool parallel);

/// U at the current state, with the groups' rotations as stored (call linearise_groups first) [J].
double elastic_energy(const Model& m, bool parallel);

/// g += dU/d(dofs) (global/dofs.hpp layout), every DoF including fixed ones.
void add_elastic_gradient(const Model& m, const GroupLinearisation& lin, Eigen::VectorXd& g,
                          bool parallel);

/// out += H v, H the Gauss-Newton Hessian of U at the current state.
void add_elastic_hessian_product(const Model& m, const GroupLinearisation& lin,
                                 const Eigen::VectorXd& v, Eigen::VectorXd& out, bool parallel);

/// The diagonal blocks of the same H: per particle the 6x6 block of (x, theta), per edge 3x3.
void add_elastic_diagonal_blocks(const Model& m, const GroupLinearisation& lin,
                                 std::vector<Matrix6d>& particle_blocks,
                                 std::vector<Eigen::Matrix3d>& edge_blocks);

/// The rods' off-diagonal blocks of the same H (between the positions of a segment's two
/// particles and its edge frame, consecutive edge frames, and a coupling's particle and edge),
/// as triplets in the DoF layout, both (a, b) and (b, a): with the diagonal blocks, the exact
/// Hessian of the rod terms, banded along each rod. couplings = false leaves out the
/// particle-edge coupling blocks (the particles' orientations then stay out of the band).
void add_rod_off_diagonal_blocks(const Model& m, std::vector<Eigen::Triplet<double>>& triplets,
                                 bool couplings = true);

}  // namespace pbdwood
