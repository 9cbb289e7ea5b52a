#pragma once
// Fracture of the shape-matching groups (Hädrich et al., "Interactive Wood Fracture", sec. 5),
// softened as fem_reference's damage softens (wood/crack_band.hpp), so that a crack dissipates
// the material's fracture energy whatever the particle spacing.
//
// After every solver step, Fracture::update:
// 1. Evaluates every group's fibre-frame stress from its co-rotated strain and the model's
//    moduli per axis, and the Hashin-type indices F of wood::failure_indices (group_failure.hpp).
// 2. Two modes soften and cut, as the FE's damage modes do:
//    - fibre tension: crack normal L; G_f0, E_L, f_t0;
//    - matrix tension (splitting, and the shear that Hashin's index adds): crack normal R or T,
//      whichever carries the larger normal stress when its band starts, then kept; G_f90,
//      E_R or E_T, f_t90.
//    Compression crushes (plasticity in the FE) and cuts nothing. Groups built around a gripped
//    or clamped particle (inverse mass 0) never soften: their motion is prescribed.
// 3. A group past its strength starts a band: its plane through its particle, with the crack
//    normal of its rest frame. Crack tracking keeps the band one group thick (update()).
// 4. The band's damage softens every link across its plane, wherever the model holds them
//    (links_across: the groups of the two layers beside it, along the mode's axes, and the rod
//    segments across, in all three components), by (1 - d). Softening the band's own group alone
//    would leave the links its neighbours hold, and the bar would not soften. A matrix band
//    softens the groups' L axis too: the model's shear moduli are G_LR = (k_L + k_R) / 4 and
//    G_LT = (k_L + k_T) / 4 (docs/solver.md, "Stiffness mapping"), so softening R and T alone
//    would leave 74 % of spruce's G_LR across a split, and a notched beam's halves would go on
//    carrying shear across it. The fibres' axial stiffness is mostly the rods' (E_L - k_L, 81 %
//    for spruce), which a split does not cut.
// 5. Its threshold kappa is the largest equivalent stretch sqrt(F) of the band so far: the
//    group's stress with the normal strain across the band measured on what crosses it (the rod
//    segments along the grain, where the rods carry the crack's opening; the pairs of the
//    group's members across the plane otherwise), not the group's own fit, which averages the
//    softened links with the intact ones beside them and lags them. The damage d(kappa) follows
//    the crack band law with r_f = 2 G E / (f^2 h), h the band's width in units of the spacing
//    (m / rho)^(1/3): one along the grain, where the rods carry the opening in one segment; two
//    across it, where the shape-matching links of the two layers of groups beside the plane do.
//    The solver reads the softened stiffnesses at its next solve. In static mode step() solves
//    the load step again with them and updates again, until no damage grows by more than
//    kStaggerTolerance (a staggered scheme: the damage converges with each load step's
//    equilibrium instead of lagging the load by a step). In dynamic steps the update stays
//    explicit: the damage lags the strain by one step, first order in dt (docs/solver.md gives
//    the figures).
// 6. At complete softening (kappa >= r_f) the links across the plane are removed (cut_group).
//    What is left of the group is intact material on one side of the crack: it does not crack
//    again in that mode. Where r_f <= 1 (a band wider than 2 G E / f^2) the law cannot soften:
//    the group is cut when its stored energy reaches G / h, at sqrt(F) = sqrt(r_f) (Bazant and
//    Oh's reduced strength for coarse bands).
// Each update costs one pass over the groups (the criterion) and, per band, work bounded by the
// size of two rings of groups, independent of the model's size.
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "pbdwood/model/model.hpp"
#include "pbdwood/solver/fracture_cut.hpp"
#include "pbdwood/solver/group_failure.hpp"
#include "wood/material.hpp"

namespace pbdwood {

class Solver;

/// The modes that soften and cut, in the rows of Fracture's damage arrays.
enum SofteningMode : int { softening_fibre = 0, softening_matrix = 1 };
inline constexpr int kSofteningModes = 2;
inline constexpr const char* kSofteningModeNames[kSofteningModes] = {"fibre_tension",
                                                                     "matrix_tension"};

/// One group cut through.
struct FractureEvent {
  double time_s = 0;
  int group = 0;
  int mode = 0;             ///< SofteningMode
  Eigen::Vector3d point;    ///< on the plane, the group's particle at rest [m]
  Eigen::Vector3d normal;   ///< the crack normal at rest (unit)
  int members_removed = 0;  ///< memberships removed from the groups near it
  int edges_cut = 0;        ///< rod segments cut
};

class Fracture {
 public:
  /// Keeps the model's intact stiffnesses; the material must have every strength and fracture
  /// energy (std::invalid_argument otherwise).
  explicit Fracture(const Model& model);

  /// Evaluates, softens and cuts after a solver step; returns the groups cut.
  int update(Solver& solver);
  /// The largest growth of any band's damage at the last update (a new band's whole damage).
  double damage_growth() const { return m_growth; }
  /// One step of a run with fracture: the solver's step and update(); in static mode then, while
  /// a group was cut or a damage grew by more than kStaggerTolerance, the load step solved again
  /// and updated (at most kStaggerSolves solves in all). Returns the groups cut.
  int step(Solver& solver);
  static constexpr double kStaggerTolerance = 1e-3;
  static constexpr int kStaggerSolves = 50;

  const std::vector<FractureEvent>& events() const { return m_events; }
  /// The energy the softening has dissipated: sum over groups and modes of the crack band law's
  /// dissipation per volume times the group's volume, completed bands included [J].
  double dissipated_energy() const;
  /// The last update's evaluation of the criterion.
  const GroupFailure& failure() const { return m_failure; }
  /// kSofteningModes x G: the damage of each group in each mode: the larger of its own band's
  /// and that its links carry (the largest of the bands they bridge, as the solver's stiffnesses
  /// have it); 1 where the group is cut through in the mode [-].
  Eigen::Matrix<double, kSofteningModes, Eigen::Dynamic> group_damage() const;
  /// Whether group g has failed in `mode`: its band started (softening, or cut through).
  bool failed(int mode, int g) const { return m_banded(mode, g) != 0; }

 private:
  using Candidates = std::vector<std::pair<double, int>>;  ///< (sqrt F, group) past strength
  /// Item 5: raises each band group's threshold to its band's stretch; the other groups past
  /// their strength become candidates of their mode. Appends the groups through to `complete`.
  void advance_bands(const Model& m, Candidates (&fresh)[kSofteningModes],
                     std::vector<int>& complete);
  /// Item 3 with crack tracking: those of `mode`'s candidates that may start bands do.
  void start_bands(const Model& m, int mode, Candidates& fresh, std::vector<int>& complete);
  /// Item 6: cuts the groups through; returns how many.
  int cut_through(Solver& solver, std::vector<int> complete);
  /// How group g may start softening in `mode` (crack tracking, start_bands()).
  enum class Start { in_band, blocked, alone };
  Start start_of(const Model& m, int mode, int g) const;
  /// Raises g's threshold in `mode` to r and its damage with it; returns whether it is through.
  bool advance(int mode, int g, double r);
  Eigen::Vector3d crack_normal(const Model& m, int mode, int g) const;
  /// The equivalent stretch sqrt(F) of g's band in `mode` (item 5).
  double band_stretch(const Model& m, int mode, int g) const;
  /// Writes the groups' stiffnesses and the rod segments' compliances for the bands' damage:
  /// each group and segment that holds links across a band group's plane (links_across) by the
  /// largest damage of the bands it bridges; the others intact. Work on the bands alone.
  void apply_softening(Model& m);
  /// The width of group g's band in `mode` (item 5), and its crack area, the cell's section
  /// (m / rho)^(2/3).
  double band_width(int mode, int g) const {
    return (mode == softening_fibre ? 1.0 : 2.0) * std::cbrt(m_volume[g]);
  }
  double band_area(int g) const { return std::pow(m_volume[g], 2.0 / 3.0); }
  /// The energy group g's band has dissipated in `mode` so far [J].
  double band_energy(int mode, int g) const;

  FractureIndex m_index;
  wood::Material m_material;
  wood::Matrix6d m_stiffness;  ///< the moduli per axis, as evaluate_group_failure
  GroupFailure m_failure;
  Eigen::Matrix3Xd m_intact_kappa;                   ///< 3 x G
  std::vector<Eigen::Vector3d> m_intact_compliance;  ///< per stretch-shear constraint
  Eigen::Matrix<double, kSofteningModes, Eigen::Dynamic> m_kappa, m_ratio, m_damage;
  Eigen::VectorXd m_volume;        ///< G: the group's particle's volume [m^3]
  std::vector<int> m_matrix_axis;  ///< G: 1 = R, 2 = T once matrix tension fails, else 0
  /// kSofteningModes x G: 1 once the group has started softening in the mode (it stays part of
  /// the band after it is cut).
  Eigen::Matrix<char, kSofteningModes, Eigen::Dynamic> m_banded;
  /// kSofteningModes x G: 1 once the group is cut in the mode.
  Eigen::Matrix<char, kSofteningModes, Eigen::Dynamic> m_through;
  /// kSofteningModes x G: the damage the bands apply to each group; per segment, to each rod
  /// segment; and those softened at the last update.
  Eigen::Matrix<double, kSofteningModes, Eigen::Dynamic> m_applied;
  std::vector<double> m_segment_damage;
  std::vector<int> m_softened_groups, m_softened_segments;
  double m_completed_energy = 0;  ///< of the bands cut through [J]
  double m_growth = 0;            ///< damage_growth()
  std::vector<FractureEvent> m_events;
};

}  // namespace pbdwood
