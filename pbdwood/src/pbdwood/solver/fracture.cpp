#include "pbdwood/solver/fracture.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "pbdwood/solver/solver.hpp"
#include "wood/crack_band.hpp"
#include "wood/failure_criterion.hpp"

namespace pbdwood {

namespace {

/// Cap on damage, as fem_reference's d_max: the residual stiffness 1e-6 of the intact one keeps
/// a softened group's stiffness positive until it is cut.
constexpr double kMaxDamage = 1.0 - 1e-6;

/// The constants of a softening mode's crack band law: its fracture energy, modulus and strength.
struct ModeConstants {
  double G, E, f;
};
ModeConstants constants(const wood::Material& m, int mode, int matrix_axis) {
  if (mode == softening_fibre) return {m.fracture.G_f0, m.elastic.E_L, m.strength.f_t0};
  return {m.fracture.G_f90, matrix_axis == 2 ? m.elastic.E_T : m.elastic.E_R, m.strength.f_t90};
}

}  // namespace

Fracture::Fracture(const Model& model) : m_index(model), m_material(model.material) {
  const wood::Material& mat = m_material;
  if (!(mat.fracture.G_f0 > 0 && mat.fracture.G_f90 > 0 && mat.density > 0))
    throw std::invalid_argument(
        "fracture needs the material's fracture energies G_f0, G_f90 and its density");
  (void)wood::failure_indices(wood::Vector6d::Zero(), mat.strength);  // every strength given
  const int groups = model.groups.size();
  m_intact_kappa = model.groups.kappa;
  for (const StretchShearConstraint& s : model.rods.stretch_shear)
    m_intact_compliance.push_back(s.compliance);
  m_kappa.setZero(kSofteningModes, groups);
  m_ratio.setZero(kSofteningModes, groups);
  m_damage.setZero(kSofteningModes, groups);
  m_volume.resize(groups);
  for (int g = 0; g < groups; ++g)
    m_volume[g] = model.particles.mass[model.groups.centre[g]] / mat.density;
  m_matrix_axis.assign(static_cast<std::size_t>(groups), 0);
  m_stiffness = axis_moduli(m_material.elastic);
  m_banded.setZero(kSofteningModes, groups);
  m_through.setZero(kSofteningModes, groups);
  m_applied.setZero(kSofteningModes, groups);
  m_segment_damage.assign(model.rods.stretch_shear.size(), 0.0);
}

void Fracture::apply_softening(Model& m) {
  // Back to intact whatever was softened at the last update, unless a band still covers it.
  const std::vector<int> groups = std::move(m_softened_groups);
  const std::vector<int> segments = std::move(m_softened_segments);
  m_softened_groups.clear();
  m_softened_segments.clear();
  for (int h : groups) m_applied.col(h).setZero();
  for (int k : segments) m_segment_damage[k] = 0;
  for (int g = 0; g < m_damage.cols(); ++g)
    for (int mode = 0; mode < kSofteningModes; ++mode) {
      const double d = m_damage(mode, g);
      if (d <= 0) continue;
      const LinksAcross links = links_across(
          m, m_index, g, m.particles.rest_x.col(m.groups.centre[g]), crack_normal(m, mode, g));
      for (int h : links.groups) {
        m_applied(mode, h) = std::max(m_applied(mode, h), d);
        m_softened_groups.push_back(h);
      }
      if (mode != softening_fibre) continue;
      for (int k : links.segments) {
        m_segment_damage[k] = std::max(m_segment_damage[k], d);
        m_softened_segments.push_back(k);
      }
    }
  const auto unique = [](std::vector<int> v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    return v;
  };
  m_softened_groups = unique(std::move(m_softened_groups));
  m_softened_segments = unique(std::move(m_softened_segments));
  for (const std::vector<int>* list :
       {&groups, static_cast<const std::vector<int>*>(&m_softened_groups)})
    for (int h : *list) {
      // Matrix damage softens L as well: the LR and LT shear are carried by k_L (header, item 4).
      const double fibre = 1 - m_applied(softening_fibre, h);
      const double matrix = 1 - m_applied(softening_matrix, h);
      m.groups.kappa.col(h) =
          m_intact_kappa.col(h).cwiseProduct(Eigen::Vector3d(fibre * matrix, matrix, matrix));
    }
  for (const std::vector<int>* list :
       {&segments, static_cast<const std::vector<int>*>(&m_softened_segments)})
    for (int k : *list)
      m.rods.stretch_shear[k].compliance = m_intact_compliance[k] / (1 - m_segment_damage[k]);
}

double Fracture::band_stretch(const Model& m, int mode, int g) const {
  // The band's strain across its plane, from the pairs of g's members on either side: their
  // separation's change along the normal, in the group's rest frame (R^T undoes its rotation),
  // least squares over the pairs, sum n.(R^T d - d0) (n.d0) / sum (n.d0)^2. It replaces the
  // normal strain of the group's own fit, which averages the band's softened links with the
  // intact ones beside them and so lags them.
  const Eigen::Vector3d n = crack_normal(m, mode, g);
  const Eigen::Vector3d point = m.particles.rest_x.col(m.groups.centre[g]);
  const Eigen::Matrix3d Rt = m.groups.rotation[g].toRotationMatrix().transpose();
  const Eigen::Matrix3Xd& X = m.particles.rest_x;
  const Eigen::Matrix3Xd& x = m.particles.x;
  double num = 0, den = 0;
  for (int a = m.groups.begin(g); a < m.groups.end(g); ++a)
    for (int b = m.groups.begin(g); b < m.groups.end(g); ++b) {
      const int i = m.groups.members[a], j = m.groups.members[b];
      if (!(n.dot(X.col(i) - point) < 0 && n.dot(X.col(j) - point) >= 0)) continue;
      const Eigen::Vector3d d0 = X.col(j) - X.col(i);
      const double along = n.dot(d0);
      num += n.dot(Rt * (x.col(j) - x.col(i)) - d0) * along;
      den += along * along;
    }
  wood::Vector6d strain = m_failure.strain.col(g);
  if (den > 0) strain[mode == softening_fibre ? wood::vL : m_matrix_axis[g]] = num / den;
  if (mode == softening_fibre) {
    // Along the grain the rods carry the band: their segments across it stretch by what the
    // crack opens.
    const LinksAcross links = links_across(m, m_index, g, point, n);
    double stretch = 0;
    for (int k : links.segments) {
      const StretchShearConstraint& c = m.rods.stretch_shear[k];
      stretch += (x.col(c.p1) - x.col(c.p0)).norm() / c.rest_length - 1;
    }
    if (!links.segments.empty())
      strain[wood::vL] = stretch / static_cast<double>(links.segments.size());
  }
  const wood::Vector6d stress = m_stiffness * strain;
  const wood::FailureIndices k = wood::failure_indices(stress, m_material.strength);
  return std::sqrt(std::max(mode == softening_fibre ? k.fibre_tension : k.matrix_tension, 0.0));
}

Eigen::Vector3d Fracture::crack_normal(const Model& m, int mode, int g) const {
  return m.groups.rest_frame[g].toRotationMatrix().col(mode == softening_fibre ? 0
                                                                               : m_matrix_axis[g]);
}

Fracture::Start Fracture::start_of(const Model& m, int mode, int g) const {
  const Eigen::Vector3d n = crack_normal(m, mode, g);
  const Eigen::Vector3d x = m.particles.rest_x.col(m.groups.centre[g]);
  const double half_band = 0.5 * std::cbrt(m_volume[g]);
  bool beside = false;
  for (int k = m.groups.begin(g); k < m.groups.end(g); ++k) {
    const int h = m_index.group_of[m.groups.members[k]];
    if (h < 0 || h == g || !m_banded(mode, h)) continue;
    const double across = n.dot(m.particles.rest_x.col(m.groups.centre[h]) - x);
    if (std::abs(across) > half_band) return Start::blocked;
    beside = true;
  }
  return beside ? Start::in_band : Start::alone;
}

bool Fracture::advance(int mode, int g, double r) {
  m_kappa(mode, g) = r;
  const ModeConstants c = constants(m_material, mode, m_matrix_axis[g]);
  const double ratio = m_ratio(mode, g) =
      wood::crack_band_ratio(c.G, c.E, c.f, band_width(mode, g));
  // r_f <= 1: no room to soften; cut where the stored energy reaches G / h.
  const bool through = ratio > 1 ? r >= ratio : r >= std::sqrt(ratio);
  const double before = m_damage(mode, g);
  m_damage(mode, g) = through ? kMaxDamage : std::min(wood::damage_of_kappa(r, ratio), kMaxDamage);
  m_growth = std::max(m_growth, m_damage(mode, g) - before);
  return through;
}

int Fracture::step(Solver& solver) {
  solver.step();
  int cuts = update(solver);
  if (solver.numerics().mode != Numerics::Mode::statics) return cuts;
  for (int solves = 1, last = cuts; solves < kStaggerSolves; ++solves) {
    if (last == 0 && m_growth <= kStaggerTolerance) break;
    solver.resolve_load_step();
    last = update(solver);
    cuts += last;
  }
  return cuts;
}

int Fracture::update(Solver& solver) {
  Model& m = solver.model();
  m_growth = 0;
  evaluate_group_failure(m, m_failure);
  std::vector<int> complete;
  Candidates fresh[kSofteningModes];
  advance_bands(m, fresh, complete);
  for (int mode = 0; mode < kSofteningModes; ++mode) start_bands(m, mode, fresh[mode], complete);
  apply_softening(m);
  const int cuts = cut_through(solver, std::move(complete));
  if (cuts > 0) apply_softening(m);
  return cuts;
}

void Fracture::advance_bands(const Model& m, Candidates (&fresh)[kSofteningModes],
                             std::vector<int>& complete) {
  for (int g = 0; g < m.groups.size(); ++g) {
    // Material held by a grip or a clamp does not break: its particles' motion is prescribed.
    if (m.particles.inv_mass[m.groups.centre[g]] == 0) continue;
    for (int mode = 0; mode < kSofteningModes; ++mode) {
      if (m_through(mode, g)) continue;
      const int row = mode == softening_fibre ? fibre_tension : matrix_tension;
      if (!m_banded(mode, g)) {
        // A group in the other mode's softening band carries that crack's opening, not the
        // strain of its material: it starts no second crack until the first is through.
        const int other = 1 - mode;
        if (m_banded(other, g) && !m_through(other, g)) continue;
        const double r = std::sqrt(std::max(m_failure.index(row, g), 0.0));
        if (r > 1) fresh[mode].push_back({r, g});
        continue;
      }
      const double r = band_stretch(m, mode, g);
      if (r <= std::max(m_kappa(mode, g), 1.0)) continue;
      if (advance(mode, g, r)) complete.push_back(g);
    }
  }
}

void Fracture::start_bands(const Model& m, int mode, Candidates& fresh,
                           std::vector<int>& complete) {
  // Crack tracking (Cervera and Chiumenti 2006, "Smeared crack approach: back to the original
  // track", IJNAM 30:1173): a candidate beside a band, in its layer (its particle within half a
  // band width of the neighbour's plane), extends it; one beside a band but out of its layer
  // waits, so that a band stays one group thick; one with no band near it starts a new crack,
  // the most stressed only, and only while no band of the mode softens (a softening band unloads
  // the body). Without this, a bar under uniform stress softens everywhere at once and
  // dissipates the energy of every band.
  std::sort(fresh.begin(), fresh.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  bool new_crack = false;
  for (int g = 0; g < m.groups.size() && !new_crack; ++g)
    new_crack = m_banded(mode, g) && !m_through(mode, g) && m_damage(mode, g) > 0;
  for (bool progress = true; progress;) {
    progress = false;
    for (auto& [r, g] : fresh) {
      if (g < 0) continue;
      // A split's normal is R or T, whichever carries the larger normal stress when its band
      // starts, then kept.
      const bool axis_unset = mode == softening_matrix && m_matrix_axis[g] == 0;
      if (axis_unset)
        m_matrix_axis[g] = m_failure.stress(wood::vR, g) >= m_failure.stress(wood::vT, g) ? 1 : 2;
      const Start start = start_of(m, mode, g);
      if (start == Start::blocked || (start == Start::alone && new_crack)) {
        if (axis_unset) m_matrix_axis[g] = 0;
        continue;
      }
      new_crack = new_crack || start == Start::alone;
      m_banded(mode, g) = 1;
      if (advance(mode, g, r)) complete.push_back(g);
      g = -1;
      progress = true;
    }
  }
}

int Fracture::cut_through(Solver& solver, std::vector<int> complete) {
  const Model& m = solver.model();
  std::sort(complete.begin(), complete.end());
  complete.erase(std::unique(complete.begin(), complete.end()), complete.end());
  int cuts = 0;
  for (int g : complete) {
    for (int mode = 0; mode < kSofteningModes; ++mode) {
      if (m_damage(mode, g) < kMaxDamage) continue;
      FractureEvent e;
      e.time_s = solver.time();
      e.group = g;
      e.mode = mode;
      e.point = m.particles.rest_x.col(m.groups.centre[g]);
      e.normal = crack_normal(m, mode, g);
      const CutCount count = cut_group(solver, m_index, g, e.point, e.normal);
      e.members_removed = count.members;
      e.edges_cut = count.edges;
      // The band is through: its dissipation is complete, and what is left of the group is
      // intact material on one side of the crack, which does not crack again in this mode.
      m_completed_energy += band_energy(mode, g);
      m_kappa(mode, g) = 0;
      m_damage(mode, g) = 0;
      m_through(mode, g) = 1;
      m_events.push_back(e);
      ++cuts;
    }
  }
  return cuts;
}

double Fracture::band_energy(int mode, int g) const {
  const double kappa = m_kappa(mode, g), ratio = m_ratio(mode, g);
  if (kappa <= 1) return 0;
  const ModeConstants c = constants(m_material, mode, m_matrix_axis[g]);
  // Per volume, in units of f eps_0 = f^2 / E. Without room to soften (r_f <= 1) nothing is
  // dissipated until the cut releases the stored G / h, r_f / 2 in those units.
  const double w = ratio > 1 ? wood::dissipated_energy_of_kappa(kappa, ratio)
                   : m_damage(mode, g) >= kMaxDamage ? 0.5 * ratio
                                                     : 0.0;
  return band_width(mode, g) * band_area(g) * c.f * c.f / c.E * w;
}

Eigen::Matrix<double, kSofteningModes, Eigen::Dynamic> Fracture::group_damage() const {
  Eigen::Matrix<double, kSofteningModes, Eigen::Dynamic> d = m_applied.cwiseMax(m_damage);
  for (int g = 0; g < d.cols(); ++g)
    for (int mode = 0; mode < kSofteningModes; ++mode)
      if (m_through(mode, g)) d(mode, g) = 1;
  return d;
}

double Fracture::dissipated_energy() const {
  double e = m_completed_energy;
  for (int g = 0; g < m_kappa.cols(); ++g)
    for (int mode = 0; mode < kSofteningModes; ++mode) e += band_energy(mode, g);
  return e;
}

}  // namespace pbdwood
