// A free body: rigid motion stays rigid, momentum is conserved, free fall is ballistic.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pbdwood/model/quaternion.hpp"
#include "pbdwood/prep/lattice_builder.hpp"
#include "pbdwood/solver/group_strain.hpp"
#include "pbdwood/solver/solver.hpp"
#include "scene_fixtures.hpp"

namespace pbdwood {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

Numerics free_numerics() {
  Numerics n;
  n.method = Numerics::Method::gauss_seidel;
  n.spacing_m = 0.01;
  n.dt_s = 1e-3;
  n.substeps = 10;
  n.iterations = 2;
  n.damping_per_s = 0;  // damping would remove momentum
  return n;
}

double max_strain(const Model& m) {
  double e = 0;
  for (int g = 0; g < m.groups.size(); ++g)
    e = std::max(e, group_strain(m, g).cwiseAbs().maxCoeff());
  return e;
}

Vector3d linear_momentum(const Model& m) {
  Vector3d p = Vector3d::Zero();
  for (int i = 0; i < m.particles.size(); ++i) p += m.particles.mass[i] * m.particles.v.col(i);
  return p;
}

Vector3d angular_momentum(const Model& m) {
  const Particles& p = m.particles;
  Vector3d L = Vector3d::Zero();
  for (int i = 0; i < p.size(); ++i) {
    L += p.mass[i] * p.x.col(i).cross(p.v.col(i));
    L += p.omega.col(i) / p.inv_inertia[i];
  }
  const RodEdges& e = m.rods.edges;
  for (int k = 0; k < e.size(); ++k) L += e.inertia[k] * e.omega.col(k);
  return L;
}

/// Puts the whole model in the rigid motion x -> R x + t with velocity V + Omega x (x - c).
void set_rigid_state(Model& m, const Eigen::Matrix3d& R, const Vector3d& t, const Vector3d& V,
                     const Vector3d& Omega) {
  Particles& p = m.particles;
  Vector3d c = Vector3d::Zero();
  for (int i = 0; i < p.size(); ++i) c += p.rest_x.col(i) / p.size();
  const Quaterniond qR(R);
  for (int i = 0; i < p.size(); ++i) {
    p.x.col(i) = R * (p.rest_x.col(i) - c) + c + t;
    p.v.col(i) = V + Omega.cross(p.x.col(i) - (c + t));
    p.q[i] = qR;  // rotated from rest (particles.hpp)
    p.omega.col(i) = Omega;
  }
  RodEdges& e = m.rods.edges;
  for (int k = 0; k < e.size(); ++k) {
    e.q[k] = qR * e.rest_q[k];
    e.omega.col(k) = Omega;
  }
  for (int g = 0; g < m.groups.size(); ++g) m.groups.rotation[g] = qR;
}

/// Position-level round-off: every correction rounds a coordinate of size |x| by eps |x|; the
/// velocity update divides that by h, so after N substeps a systematic rounding bias can have
/// moved a particle by up to eps |x| C N^2 / 2, with C the corrections per particle and substep
/// (iterations x (19 group memberships + 4 rod constraints)).
double roundoff_drift(long substeps, int iterations, double x_max) {
  const double C = iterations * 23.0;
  return 0.5 * std::numeric_limits<double>::epsilon() * x_max * C * double(substeps) *
         double(substeps);
}

/// The matching bound for linear momentum: N substeps x n particles x C corrections, each an
/// impulse of m eps |x| / h.
double roundoff_momentum(const Model& m, long substeps, int iterations, double h) {
  const double x_max = m.particles.x.cwiseAbs().maxCoeff();
  return std::numeric_limits<double>::epsilon() * x_max / h * m.particles.mass.sum() * iterations *
         23.0 * double(substeps);
}

class FreeBody : public ::testing::Test {
 protected:
  wood::Scene scene = test::beam_scene("[0.1, 0.03, 0.04]", R"("end_time_s": 1)");
  Numerics numerics = free_numerics();
  Model model = build_lattice_model(scene, numerics);
};

TEST_F(FreeBody, TranslatedAndRotatedRestStateStaysUndeformed) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.1, Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  set_rigid_state(model, R, Vector3d(0.3, -0.2, 1.0), Vector3d::Zero(), Vector3d::Zero());
  const Eigen::Matrix3Xd x0 = model.particles.x;
  Solver solver(model, numerics);
  for (int f = 0; f < 20; ++f) solver.step();
  // The rest state transformed rigidly satisfies every constraint: nothing may move beyond
  // round-off (coordinates here are ~1 m).
  EXPECT_LT((model.particles.x - x0).cwiseAbs().maxCoeff(),
            roundoff_drift(20L * numerics.substeps, numerics.iterations, x0.cwiseAbs().maxCoeff()));
  EXPECT_LT(max_strain(model), 1e-10);
}

TEST_F(FreeBody, FreeFlightConservesMomentumAndStaysRigid) {
  const Vector3d V(0.5, -0.2, 0.3), Omega(0.0, 2.0, 1.0);
  set_rigid_state(model, Eigen::Matrix3d::Identity(), Vector3d::Zero(), V, Omega);
  Solver solver(model, numerics);
  solver.substep(numerics.substep_s());  // velocities now consistent with the constraints
  const Vector3d P0 = linear_momentum(model), L0 = angular_momentum(model);
  const int frames = 200;  // 0.2 s, a sixteenth of a revolution
  for (int f = 0; f < frames; ++f) solver.step();
  // Every kernel moves its particles with equal and opposite impulses: linear momentum to
  // round-off.
  EXPECT_LT((linear_momentum(model) - P0).norm(),
            roundoff_momentum(model, long(frames) * numerics.substeps, numerics.iterations,
                              numerics.substep_s()));
  // Group corrections are made torque-free (shape_matching.cpp, pass 2) and the rod kernels
  // exchange equal and opposite angular impulses. What is left is the splitting error of the
  // prediction: moving along the tangent and projecting back changes |r| at second order, a
  // relative (Omega h)^2 = 5e-8 per substep, at most N (Omega h)^2 over N substeps.
  const double Oh = Omega.norm() * numerics.substep_s();
  EXPECT_LT((angular_momentum(model) - L0).norm(),
            double(frames) * numerics.substeps * Oh * Oh * L0.norm());
  // Rigid rotation stays rigid up to that centripetal residual, accumulated by the unconverged
  // projection: it must stay two orders below the 1e-3 strain at which wood starts to fail.
  EXPECT_LT(max_strain(model), 1e-5);
}

TEST_F(FreeBody, DampingRemovesMomentumAtItsRateWhateverTheStep) {
  // damping_per_s is a rate c in 1/s: a free body's velocities decay as exp(-c t). A rigid
  // translation carries no elastic force, so each step of length h multiplies the momentum by
  // exactly exp(-c h) in either solver, and after T it is exp(-c T) to round-off for any h.
  const double c = 100, T = 0.02;
  const Vector3d V(0.5, -0.2, 0.3);
  for (Numerics::Method method : {Numerics::Method::gauss_seidel, Numerics::Method::global})
    for (int substeps : {2, 10}) {
      Numerics n = free_numerics();
      n.method = method;
      n.substeps = substeps;
      n.damping_per_s = c;
      Model m = build_lattice_model(scene, n);
      set_rigid_state(m, Eigen::Matrix3d::Identity(), Vector3d::Zero(), V, Vector3d::Zero());
      const Vector3d P0 = linear_momentum(m);
      Solver solver(m, n);
      const int frames = static_cast<int>(std::lround(T / n.dt_s));
      for (int f = 0; f < frames; ++f) solver.step();
      EXPECT_NEAR(linear_momentum(m).norm() / P0.norm(), std::exp(-c * T), 1e-9)
          << n.method_name() << ", " << substeps << " steps per frame";
    }
}

TEST_F(FreeBody, FreeFallFollowsTheBallisticTrajectory) {
  scene.gravity = Vector3d(0, 0, -9.81);
  model = build_lattice_model(scene, numerics);
  const double z0 = model.particles.rest_x.row(2).mean();
  Solver solver(model, numerics);
  const int frames = 100;
  for (int f = 0; f < frames; ++f) solver.step();
  const double h = numerics.substep_s(), t = solver.time();
  const long n = static_cast<long>(frames) * numerics.substeps;
  const double z = model.particles.x.row(2).mean();
  // Symplectic Euler (v += h g; x += h v) gives z_n = z0 - g h^2 n (n + 1) / 2 up to round-off ...
  EXPECT_NEAR(z, z0 - 9.81 * h * h * n * (n + 1) / 2.0,
              roundoff_drift(n, numerics.iterations, model.particles.x.cwiseAbs().maxCoeff()));
  // ... which is the analytic parabola up to its first-order error g h t / 2.
  EXPECT_NEAR(z, z0 - 0.5 * 9.81 * t * t, 0.5 * 9.81 * h * t * (1 + 1e-9));
  EXPECT_LT(max_strain(model), 1e-10);
}

TEST_F(FreeBody, BlowUpIsReportedWithStepAndParticle) {
  Solver solver(model, numerics);
  solver.step();
  model.particles.x(1, 7) = std::numeric_limits<double>::quiet_NaN();
  try {
    solver.step();
    FAIL() << "a NaN state must stop the run";
  } catch (const BlowUpError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("step 2"), std::string::npos) << what;
    EXPECT_NE(what.find("particle"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace pbdwood

namespace pbdwood {
namespace {

TEST(Ground, ADroppedBlockComesToRestOnTheGround) {
  // A 4 x 2 x 2 cm block released 1 cm above the ground plane z = 0 under gravity: it must land
  // and rest with its lowest particles one radius above the plane (the contact is a hard
  // constraint), not pass through it.
  wood::Scene scene = test::beam_scene(
      "[0.04, 0.02, 0.02]",
      R"("gravity": [0, 0, -9.81], "ground": {"normal": [0, 0, 1], "offset_m": -0.01}, "end_time_s": 1)");
  for (const auto method : {Numerics::Method::global, Numerics::Method::gauss_seidel}) {
    Numerics n;
    n.method = method;
    n.spacing_m = 0.01;
    n.substeps = 10;
    n.iterations = 2;
    n.damping_per_s = 50;
    Model model = build_lattice_model(scene, n);
    ASSERT_TRUE(model.ground.enabled);
    Solver solver(model, n);
    for (int f = 0; f < 300; ++f) solver.step();
    const double radius = model.particles.radius.maxCoeff();
    const double lowest = model.particles.x.row(2).minCoeff();
    // Resting on the plane: one radius above it, to the weight's compression of a contact-free
    // lattice (sub-micrometre for spruce) and the solver's residual.
    EXPECT_NEAR(lowest, -0.01 + radius, 1e-5) << n.method_name();
    EXPECT_LT(model.particles.v.cwiseAbs().maxCoeff(), 1e-3) << n.method_name();
  }
}

// Cutouts remove the lattice sites inside them (a notch: 2 x 2 x 1 of the 10 x 2 x 2 sites).
TEST(LatticeBuilder, CutoutsRemoveTheirSites) {
  const std::string head =
      R"({"name": "notched", "geometry": {"type": "box", "size": [0.1, 0.02, 0.02])";
  const std::string rest = R"(, "fibers": {"type": "uniform", "L": [1, 0, 0], "R": [0, 1, 0]},
      "material": {"preset": "sitka-spruce"}, "end_time_s": 0.01)";
  Numerics n = free_numerics();  // spacing 0.01 m, no jitter: site centres at 0.005 + 0.01 k
  const Model whole = build_lattice_model(wood::parse_scene(head + "}" + rest + "}", "a.json"), n);
  const wood::Box notch{{0.04, -1, -1}, {0.06, 1, 0.01}};
  const Model notched = build_lattice_model(
      wood::parse_scene(head + R"(, "cutouts": [[[0.04, -1, -1], [0.06, 1, 0.01]]]})" + rest + "}",
                        "b.json"),
      n);
  EXPECT_EQ(whole.particles.size(), 40);
  EXPECT_EQ(notched.particles.size(), 36);
  for (int i = 0; i < notched.particles.size(); ++i)
    EXPECT_FALSE(notch.contains(notched.particles.rest_x.col(i)));
}

// Roller supports: a beam on two rollers under a load at midspan, a few frames of a sudden load.
// The rollers' particles keep their mass and move, but never along the normal (the projection
// comes last in every iteration, so n . (x - X) is zero to round-off of the positions, ~1e-17 m);
// a roller with a tilted normal holds too; and the rollers push on the beam along their normal,
// upward here, against the load.
TEST(Roller, HoldsItsParticlesOnItsPlaneAndLetsThemSlide) {
  const wood::Scene scene = test::beam_scene(
      "[0.2, 0.03, 0.03]",
      R"("supports": [{"name": "left", "type": "roller", "box": [[-1, -1, -1], [0.01, 1, 0.01]],
                       "normal": [0, 0, 1]},
                      {"name": "right", "type": "roller", "box": [[0.19, -1, -1], [1, 1, 0.01]],
                       "normal": [0, 0.6, 0.8]}],
         "loads": [{"name": "mid", "type": "force", "box": [[0.09, -1, 0.02], [0.11, 1, 1]],
                    "value": [0, 0, -200]}],
         "end_time_s": 1)");
  const Numerics n = test::numerics(20, 2);
  Model model = build_lattice_model(scene, n);
  ASSERT_EQ(model.handles[0].kind, Handle::Kind::roller);
  ASSERT_EQ(model.handles[0].particles.size(), 3u);
  Solver solver(model, n);
  for (int f = 0; f < 5; ++f) solver.step();
  const Particles& p = model.particles;
  for (int k = 0; k < 2; ++k) {
    const Handle& roller = model.handles[k];
    double slide = 0;
    for (int i : roller.particles) {
      EXPECT_GT(p.inv_mass[i], 0.0);
      const Eigen::Vector3d u = p.x.col(i) - p.rest_x.col(i);
      EXPECT_LT(std::abs(roller.normal.dot(u)), 1e-15) << roller.name;
      slide = std::max(slide, u.norm());
    }
    // The beam bends, so the supported ends slide and turn: far more than round-off.
    EXPECT_GT(slide, 1e-7) << roller.name;
    const Eigen::Vector3d r = solver.handle_state(k).reaction;
    EXPECT_GT(r.z(), 1.0) << roller.name;
    EXPECT_LT((r - r.dot(roller.normal) * roller.normal).norm(), 1e-12 * r.norm()) << roller.name;
  }
}

// The example three-point bending scene (docs/verification.md, "Both methods") builds: each of its
// five roller supports holds one line of particles along y at the bottom (5 at 1 cm), and none
// of them is kinematic.
TEST(Roller, ExampleThreePointSceneHoldsOneLinePerSupport) {
  const wood::Scene scene = wood::load_scene(PBDWOOD_SCENES_DIR "/spruce-3pb.json");
  const Model model = build_lattice_model(scene, resolve_numerics(scene));
  int rollers = 0;
  for (const Handle& hd : model.handles) {
    if (hd.kind != Handle::Kind::roller) continue;
    ++rollers;
    ASSERT_EQ(hd.particles.size(), 5u) << hd.name;
    for (int i : hd.particles) {
      EXPECT_NEAR(model.particles.rest_x(2, i), 0.005, 1e-12) << hd.name;
      EXPECT_GT(model.particles.inv_mass[i], 0.0) << hd.name;
    }
  }
  EXPECT_EQ(rollers, 5);
}

}  // namespace
}  // namespace pbdwood

namespace pbdwood {
namespace {

TEST(JitteredLattice, IsDisplacedWithinItsBoundAndItsRestStateIsStressFree) {
  // Jitter moves every particle off its lattice site by up to jitter x cell size per fibre axis
  // (lattice_builder.cpp), and the rest state is whatever was built: groups, rods and couplings
  // take their rest shapes from it, so the jittered body, released from rest and moved rigidly,
  // must stay undeformed exactly as the regular one does (TranslatedAndRotatedRest...).
  const wood::Scene scene = test::beam_scene("[0.1, 0.03, 0.04]", R"("end_time_s": 1)");
  Numerics n = free_numerics();
  const Model regular = build_lattice_model(scene, n);
  n.jitter = 0.3;
  Model model = build_lattice_model(scene, n);
  ASSERT_EQ(model.particles.size(), regular.particles.size());
  const Eigen::Array3Xd offset = (model.particles.rest_x - regular.particles.rest_x).array().abs();
  const Eigen::Array3d bound =
      n.jitter * model.cell_size.array();  // fibres along x: world = fibre axes
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(offset.row(a).maxCoeff(), bound[a] * (1 + 1e-12));
    EXPECT_GT(offset.row(a).maxCoeff(), 0.5 * bound[a]);  // it did jitter (uniform draws)
  }

  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Vector3d(0.3, 1, -0.4).normalized()).toRotationMatrix();
  set_rigid_state(model, R, Vector3d(-0.1, 0.2, 0.5), Vector3d::Zero(), Vector3d::Zero());
  const Eigen::Matrix3Xd x0 = model.particles.x;
  Solver solver(model, n);
  for (int f = 0; f < 20; ++f) solver.step();
  EXPECT_LT((model.particles.x - x0).cwiseAbs().maxCoeff(),
            roundoff_drift(20L * n.substeps, n.iterations, x0.cwiseAbs().maxCoeff()));
  EXPECT_LT(max_strain(model), 1e-10);
}

}  // namespace
}  // namespace pbdwood
