// Sampled fibre fields (wood/fibre_file.hpp, wood/fibre_samples.hpp): the interpolant is exact at
// the samples and for a uniform field, continuous, and converges at first order to a curved grain;
// CSV and legacy VTK give the same field; every rejection rule names the file, the line and the
// problem; a scene names the file relative to itself.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "wood/fibre_file.hpp"
#include "wood/scene.hpp"

namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  const fs::path dir =
      fs::temp_directory_path() /
      ("wood-fibre-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir);
  return dir;
}

fs::path write(const fs::path& file, const std::string& text) {
  std::ofstream(file) << text;
  return file;
}

/// A frame field to sample: L, R at x.
struct Frame {
  Eigen::Vector3d L, R;
};

/// Grain along circles about the z axis (the arc field of FiberField): R radial, L = R x z.
Frame arc(const Eigen::Vector3d& x) {
  const Eigen::Vector3d R = Eigen::Vector3d(x.x(), x.y(), 0).normalized();
  return {R.cross(Eigen::Vector3d::UnitZ()), R};
}

/// CSV of `field` on a grid of spacing h over [lo, hi].
template <class Field>
std::string grid_csv(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double h, Field field) {
  std::ostringstream s;
  s.precision(17);
  s << "x,y,z,Lx,Ly,Lz,Rx,Ry,Rz\n";
  for (double x = lo.x(); x <= hi.x() + 1e-12; x += h)
    for (double y = lo.y(); y <= hi.y() + 1e-12; y += h)
      for (double z = lo.z(); z <= hi.z() + 1e-12; z += h) {
        const Frame f = field(Eigen::Vector3d(x, y, z));
        s << x << "," << y << "," << z << "," << f.L.x() << "," << f.L.y() << "," << f.L.z() << ","
          << f.R.x() << "," << f.R.y() << "," << f.R.z() << "\n";
      }
  return s.str();
}

double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));  // axes: a and -a agree
}

std::shared_ptr<const wood::FibreSamples> read(const fs::path& file,
                                               const wood::FibreFileOptions& options = {}) {
  return wood::read_fibre_file(file, options, "scene.json: fibers.file: ");
}

/// The message of read_fibre_file's SceneError, or "" if it read.
std::string error_of(const fs::path& file, const wood::FibreFileOptions& options = {}) {
  try {
    read(file, options);
  } catch (const wood::SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FibreFile, UniformGrainIsReproducedExactlyEverywhere) {
  // Shepard weights are normalised, so equal samples give themselves back: to rounding.
  const Eigen::Vector3d L = Eigen::Vector3d(1, 1, 0).normalized(), R = Eigen::Vector3d::UnitZ();
  const auto field = read(write(
      scratch() / "u.csv", grid_csv({0, 0, 0}, {0.2, 0.1, 0.1}, 0.05, [&](const Eigen::Vector3d&) {
        return Frame{L, R};
      })));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.1, 0.3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d Q = field->frame_at({u(rng), u(rng), u(rng)});
    EXPECT_LT((Q.col(0) - L).norm(), 1e-14);
    EXPECT_LT((Q.col(1) - R).norm(), 1e-14);
    EXPECT_LT((Q.transpose() * Q - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(Q.determinant(), 1.0, 1e-14);
  }
}

TEST(FibreFile, InterpolantIsExactAtTheSamples) {
  const auto field =
      read(write(scratch() / "a.csv", grid_csv({0.2, 0.1, 0}, {0.4, 0.3, 0.1}, 0.05, arc)));
  const Eigen::Matrix3Xd& x = field->positions();
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const Frame exact = arc(x.col(i));
    const Eigen::Matrix3d Q = field->frame_at(x.col(i));
    EXPECT_LT(angle(Q.col(0), exact.L), 1e-12);
    EXPECT_LT(angle(Q.col(1), exact.R), 1e-12);
  }
}

TEST(FibreFile, CurvedGrainConvergesAtFirstOrder) {
  // Shepard interpolation is first order: the error is at most the spread of the blended
  // samples, O(h |grad L|) with |grad L| = 1 / r for the arc (r >= 0.2 m here). Halving h must
  // about halve the error (ratio 2; at least 1.6 is asked), and the worst error must stay below
  // the blended samples' reach (~2 h) times |grad L|.
  const fs::path dir = scratch();
  std::vector<double> worst;
  for (double h : {0.04, 0.02}) {
    const auto field = read(write(dir / (h > 0.03 ? "coarse.csv" : "fine.csv"),
                                  grid_csv({0.1, 0.1, -0.1}, {0.5, 0.5, 0.1}, h, arc)));
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.2, 0.4), w(-0.05, 0.05);
    double e = 0;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d x(u(rng), u(rng), w(rng));
      e = std::max(e, angle(field->frame_at(x).col(0), arc(x).L));
    }
    std::cout << "  arc sampled at h = " << h << " m: worst L error " << e << " rad\n";
    EXPECT_LT(e, 2 * h / 0.2);
    worst.push_back(e);
  }
  EXPECT_GT(worst[0] / worst[1], 1.6);
}

TEST(FibreFile, InterpolantIsContinuous) {
  // Where the set of nearest samples changes, plain inverse-distance weighting over k neighbours
  // jumps; the modified weights vanish there. A continuous field's largest change between
  // neighbouring evaluation points halves with the step; a jump would not.
  const auto field =
      read(write(scratch() / "c.csv", grid_csv({0.1, 0.1, -0.1}, {0.5, 0.5, 0.1}, 0.04, arc)));
  const Eigen::Vector3d a(0.21, 0.23, 0.013), b(0.39, 0.33, -0.021);
  std::vector<double> largest;
  for (int n : {4000, 8000}) {
    double m = 0;
    Eigen::Vector3d prev = field->frame_at(a).col(0);
    for (int i = 1; i <= n; ++i) {
      const Eigen::Vector3d L = field->frame_at(a + (b - a) * i / n).col(0);
      m = std::max(m, angle(L, prev));
      prev = L;
    }
    largest.push_back(m);
  }
  EXPECT_GT(largest[0] / largest[1], 1.8);
}

TEST(FibreFile, CsvAndVtkGiveTheSameField) {
  const fs::path dir = scratch();
  std::ostringstream csv, vtk;
  csv.precision(17);
  vtk.precision(17);
  std::vector<Eigen::Vector3d> x;
  for (double a = 0.2; a <= 0.41; a += 0.05)
    for (double b = 0.1; b <= 0.31; b += 0.05) x.push_back({a, b, 0.01 * a});
  csv << "# a comment\nLx,Ly,Lz,x,y,z,extra\n";
  vtk << "# vtk DataFile Version 3.0\nsamples\nASCII\nDATASET POLYDATA\nPOINTS " << x.size()
      << " double\n";
  for (const auto& p : x) vtk << p.x() << " " << p.y() << " " << p.z() << "\n";
  vtk << "VERTICES " << x.size() << " " << 2 * x.size() << "\n";
  for (std::size_t i = 0; i < x.size(); ++i) vtk << "1 " << i << "\n";
  vtk << "POINT_DATA " << x.size() << "\nSCALARS id int 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < x.size(); ++i) vtk << i << "\n";
  vtk << "VECTORS L double\n";
  for (const auto& p : x) {
    const Frame f = arc(p);
    csv << f.L.x() << "," << f.L.y() << "," << f.L.z() << "," << p.x() << "," << p.y() << ","
        << p.z() << ",9\n";
    vtk << f.L.x() << " " << f.L.y() << " " << f.L.z() << "\n";
  }
  // L from the file, R from the reference direction: normal to L, as near to z as it can be.
  wood::FibreFileOptions options;
  options.radial_reference = Eigen::Vector3d::UnitZ();
  const auto a = read(write(dir / "f.csv", csv.str()), options);
  const auto b = read(write(dir / "f.vtk", vtk.str()), options);
  for (double s : {0.0, 0.3, 0.77}) {
    const Eigen::Vector3d p(0.23 + 0.1 * s, 0.17 + 0.05 * s, 0.002);
    EXPECT_LT((a->frame_at(p) - b->frame_at(p)).norm(), 1e-14);
    EXPECT_LT(std::abs(a->frame_at(p).col(1).dot(Eigen::Vector3d::UnitZ()) - 1), 1e-12);
  }
}

TEST(FibreFile, EachRejectionNamesTheFileTheLineAndTheProblem) {
  const fs::path dir = scratch();
  const std::string head = "x,y,z,Lx,Ly,Lz,Rx,Ry,Rz\n";
  struct Case {
    std::string name, text, expected;
  };
  const std::vector<Case> cases = {
      {"nocol.csv", "x,y,z,Lx,Ly\n0,0,0,1,0\n", "the header has no column 'Lz'"},
      {"partial.csv", "x,y,z,Lx,Ly,Lz,Rx\n0,0,0,1,0,0,0\n", "some of Rx, Ry, Rz but not all"},
      {"count.csv", head + "0,0,0,1,0,0,0,1,0\n0,0,0,1,0\n", "line 3: has 5 fields, the header 9"},
      {"text.csv", head + "0,0,zero,1,0,0,0,1,0\n", "line 2: z: 'zero' is not a number"},
      {"nan.csv", head + "0,0,0,nan,0,0,0,1,0\n", "line 2: Lx: nan is not finite"},
      {"zeroL.csv", head + "0,0,0,0,0,0,0,1,0\n", "line 2: L is zero"},
      {"zeroR.csv", head + "0,0,0,1,0,0,0,0,0\n", "line 2: R is zero"},
      {"skew.csv", head + "0,0,0,1,0,0,0,1,0\n1,0,0,1,0,0,1,1,0\n",
       "line 3: R is not normal to L (|L.R| = 0.707"},
      {"empty.csv", head, "holds no samples"},
      {"noheader.csv", "\n# only a comment\n", "has no header row"},
      {"noR.csv", "x,y,z,Lx,Ly,Lz\n0,0,0,1,0,0\n", "has no R"},
      {"grain.txt", head, "unknown extension '.txt'"},
      {"bin.vtk", "# vtk DataFile Version 3.0\nt\nBINARY\n", "line 3: is 'BINARY' VTK"},
      {"notvtk.vtk", "hello\n", "is not a legacy VTK file"},
      {"noL.vtk",
       "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 1 double\n0 0 0\n",
       "has no point data vectors named 'L'"},
      {"count.vtk",
       "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 1 double\n0 0 0\n"
       "POINT_DATA 2\n",
       "line 7: POINT_DATA 2 but 1 points"},
      {"short.vtk",
       "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 2 double\n0 0 0\n",
       "ends where a point coordinate was expected"},
      {"section.vtk", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nBOGUS 3\n",
       "line 5: unknown section 'BOGUS'"},
  };
  for (const Case& c : cases) {
    const fs::path file = write(dir / c.name, c.text);
    const std::string message = error_of(file);
    EXPECT_NE(message.find("scene.json: fibers.file: " + file.string()), std::string::npos)
        << c.name << ": " << message;
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.name << ": " << message;
  }
  // A reference direction along the file's L gives no radial direction.
  wood::FibreFileOptions along;
  along.radial_reference = Eigen::Vector3d::UnitX();
  EXPECT_NE(error_of(write(dir / "along.csv", "x,y,z,Lx,Ly,Lz\n0,0,0,2,0,0\n"), along)
                .find("line 2: L lies along fibers.R"),
            std::string::npos);
  EXPECT_NE(error_of(write(dir / "both.csv", head + "0,0,0,1,0,0,0,1,0\n"), along)
                .find("holds R, and fibers.R gives another"),
            std::string::npos);
  EXPECT_NE(error_of(dir / "missing.csv").find("cannot be read"), std::string::npos);
}

TEST(FibreFile, SceneNamesTheFileRelativeToItself) {
  const fs::path dir = scratch();
  fs::create_directories(dir / "data");
  write(dir / "data" / "grain.csv", grid_csv({0.2, 0.1, 0}, {0.4, 0.3, 0.1}, 0.05, arc));
  const std::string scene = R"({
    "name": "t",
    "geometry": {"type": "box", "size": [1, 0.1, 0.1]},
    "fibers": {"type": "file", "file": "data/grain.csv", "scale": 1},
    "material": {"preset": "sitka-spruce"},
    "supports": [{"name": "root", "type": "clamp", "box": [[-1, -1, -1], [0, 1, 1]]}],
    "loads": [],
    "end_time_s": 1.0
  })";
  const wood::Scene s = wood::load_scene(write(dir / "scene.json", scene));
  ASSERT_EQ(s.fibers.type, wood::FiberField::Type::file);
  const Eigen::Vector3d x(0.3, 0.2, 0.05);
  EXPECT_LT(angle(s.fibers.frame_at(x).col(0), arc(x).L), 1e-12);  // a sample

  auto error = [&](const std::string& fibers) {
    std::string text = scene;
    text.replace(text.find(R"({"type": "file")"),
                 text.find("},\n    \"material\"") - text.find(R"({"type": "file")") + 1, fibers);
    try {
      wood::load_scene(write(dir / "bad.json", text));
    } catch (const wood::SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(R"({"type": "file", "file": "nowhere.csv"})").find("fibers.file: no such file"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "file", "file": "data/grain.csv", "L": [1, 0, 0]})")
                .find("fibers.L: unknown key"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "file", "file": "data/grain.csv", "scale": 0})")
                .find("fibers.scale: must be > 0"),
            std::string::npos);
  EXPECT_NE(error(R"({"type": "file"})").find("fibers.file: missing required key"),
            std::string::npos);
}
