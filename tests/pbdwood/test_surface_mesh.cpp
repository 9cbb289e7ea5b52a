// Reading and checking closed surfaces (pbdwood/mesh/surface_mesh.hpp): every rejection rule has
// a test that asserts its message, and a valid surface gives the inside test and volume of the
// solid it bounds.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "pbdwood/mesh/surface_mesh.hpp"
#include "wood/scene.hpp"

using namespace pbdwood;
namespace fs = std::filesystem;

namespace {

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "pbdwood_surface_mesh_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

// The unit cube's 8 corners (v 1..8 in OBJ numbering: corner i has x = i&1, y = i>>1&1, z = i>>2&1)
// and its 12 outward triangles.
const std::string kCubeVertices =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n";
const char* const kCubeFaces[12] = {"f 1 3 4", "f 1 4 2", "f 5 6 8", "f 5 8 7",
                                    "f 1 2 6", "f 1 6 5", "f 3 7 8", "f 3 8 4",
                                    "f 1 5 7", "f 1 7 3", "f 2 4 8", "f 2 8 6"};

std::string cube_obj(int skip = -1, int flip = -1) {
  std::string s = kCubeVertices;
  for (int f = 0; f < 12; ++f) {
    if (f == skip) continue;
    std::string face = kCubeFaces[f];
    if (f == flip || flip == 12) {  // 12: flip every face
      const auto a = face.find(' ', 2), b = face.find(' ', a + 1);
      face = "f " + face.substr(b + 1) + " " + face.substr(a + 1, b - a - 1) + " " +
             face.substr(2, a - 2);
    }
    s += face + "\n";
  }
  return s;
}

std::string rejection(const std::string& name, const std::string& text) {
  try {
    const SurfaceMesh m = read_surface_mesh(write_file(name, text), 1.0, "geometry.file");
    check_closed_surface(m, "geometry.file: " + name);
  } catch (const wood::SceneError& e) {
    return e.what();
  }
  return "";
}

// Two tetrahedra (outward) that share the vertex or the edge named by the second's first corners.
std::string two_tetrahedra(const std::string& second_vertices) {
  return "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n" + second_vertices +
         "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nf 5 7 6\nf 5 6 8\nf 5 8 7\nf 6 7 8\n";
}

}  // namespace

TEST(SurfaceMesh, CubeIsAcceptedWithItsVolumeAndInside) {
  const SurfaceMesh m = read_surface_mesh(write_file("cube.obj", cube_obj()), 0.5, "geometry.file");
  EXPECT_EQ(m.vertices.cols(), 8);
  EXPECT_EQ(m.triangles.cols(), 12);
  EXPECT_NO_THROW(check_closed_surface(m, "cube"));
  const SolidRegion solid(m);
  EXPECT_NEAR(solid.volume(), 0.125, 1e-15);  // scale 0.5: a 0.5 m cube
  EXPECT_TRUE(solid.inside({0.25, 0.25, 0.25}));
  EXPECT_TRUE(solid.inside({0.49, 0.01, 0.3}));
  EXPECT_FALSE(solid.inside({0.51, 0.25, 0.25}));
  EXPECT_FALSE(solid.inside({-0.01, 0.25, 0.25}));
  EXPECT_NEAR(solid.distance_to_surface({0.25, 0.25, 0.1}), 0.1, 1e-15);
  EXPECT_NEAR(solid.distance_to_surface({1.0, 0.25, 0.25}), 0.5, 1e-15);
}

TEST(SurfaceMesh, StlRepeatsVerticesPerTriangleAndTheyAreMerged) {
  // The cube as ASCII STL: 12 facets of 3 vertices each, 36 vertices that are 8 points.
  const SurfaceMesh obj = read_surface_mesh(write_file("c.obj", cube_obj()), 1.0, "g");
  std::string stl = "solid cube\n";
  for (Eigen::Index f = 0; f < obj.triangles.cols(); ++f) {
    stl += " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto x = obj.vertices.col(obj.triangles(k, f));
      stl += "   vertex " + std::to_string(x.x()) + " " + std::to_string(x.y()) + " " +
             std::to_string(x.z()) + "\n";
    }
    stl += "  endloop\n endfacet\n";
  }
  stl += "endsolid cube\n";
  const SurfaceMesh m = read_surface_mesh(write_file("cube.stl", stl), 1.0, "geometry.file");
  EXPECT_EQ(m.vertices.cols(), 8);
  EXPECT_NO_THROW(check_closed_surface(m, "cube.stl"));
  EXPECT_NEAR(SolidRegion(m).volume(), 1.0, 1e-14);
}

TEST(SurfaceMesh, GmshTrianglesAreRead) {
  // A tetrahedron's surface in the MSH 2.2 ASCII format; node tags need not be consecutive.
  const std::string msh =
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n10 0 0 0\n20 1 0 0\n30 0 1 0\n"
      "40 0 0 1\n$EndNodes\n$Elements\n4\n1 2 2 1 1 10 30 20\n2 2 2 1 1 10 20 40\n"
      "3 2 2 1 1 10 40 30\n4 2 2 1 1 20 30 40\n$EndElements\n";
  const SurfaceMesh m = read_surface_mesh(write_file("tet.msh", msh), 2.0, "geometry.file");
  EXPECT_EQ(m.triangles.cols(), 4);
  EXPECT_NO_THROW(check_closed_surface(m, "tet.msh"));
  EXPECT_NEAR(SolidRegion(m).volume(), 8.0 / 6.0, 1e-14);
}

TEST(SurfaceMesh, OpenSurfaceIsRejectedWithItsBoundaryEdges) {
  const std::string e = rejection("open.obj", cube_obj(/*skip=*/0));
  EXPECT_NE(e.find("open.obj: not closed"), std::string::npos) << e;
  EXPECT_NE(e.find(": 3 edges, e.g. the edge ("), std::string::npos) << e;
}

TEST(SurfaceMesh, OneFlippedTriangleIsRejectedAsInconsistentlyOriented) {
  const std::string e = rejection("flip.obj", cube_obj(-1, /*flip=*/3));
  EXPECT_NE(e.find("inconsistently oriented"), std::string::npos) << e;
  EXPECT_NE(e.find(": 3 edges"), std::string::npos) << e;
}

TEST(SurfaceMesh, InwardSurfaceIsRejectedAsInverted) {
  const std::string e = rejection("inverted.obj", cube_obj(-1, /*flip=*/12));
  EXPECT_NE(e.find("inverted"), std::string::npos) << e;
  EXPECT_NE(e.find("signed volume -1 m^3"), std::string::npos) << e;
}

TEST(SurfaceMesh, EdgeOfFourTrianglesIsRejectedAsNotManifold) {
  // The second tetrahedron shares the edge (0,0,0)-(1,0,0) with the first.
  const std::string e =
      rejection("edge.obj", two_tetrahedra("v 0 0 0\nv 1 0 0\nv 0 -1 0\nv 0 0 -1\n"));
  EXPECT_NE(e.find("not manifold: edges of more than two triangles: 1 edges"), std::string::npos)
      << e;
}

TEST(SurfaceMesh, TouchingAtAVertexIsRejectedAsNotManifold) {
  const std::string e =
      rejection("vertex.obj", two_tetrahedra("v 0 0 0\nv -1 0 0\nv 0 -1 0\nv 0 0 -1\n"));
  EXPECT_NE(e.find("not manifold: vertices where separate parts of the surface touch: 1 vertices, "
                   "e.g. the vertex (0, 0, 0)"),
            std::string::npos)
      << e;
}

TEST(SurfaceMesh, ZeroAreaTriangleIsRejectedAsDegenerate) {
  // The cube with its first face's second corner, (0, 1, 0), moved onto the line of the other two.
  std::string s = cube_obj();
  s.replace(s.find("v 0 1 0"), 7, "v 0.5 0.5 0");
  const std::string e = rejection("degenerate.obj", s);
  EXPECT_NE(e.find("degenerate triangles (zero area)"), std::string::npos) << e;
}

TEST(SurfaceMesh, OverlappingShellsAreRejectedAsSelfIntersecting) {
  // Two closed, outward tetrahedra, the second shifted into the first.
  const std::string e =
      rejection("overlap.obj", two_tetrahedra("v 0.2 0.2 0.2\nv 1.2 0.2 0.2\nv 0.2 1.2 0.2\n"
                                              "v 0.2 0.2 1.2\n"));
  EXPECT_NE(e.find("self-intersecting"), std::string::npos) << e;
  EXPECT_NE(e.find("pairs of triangles, e.g. face "), std::string::npos) << e;
}

TEST(SurfaceMesh, QuadrilateralIsRejectedAsNotTriangulated) {
  const std::string e = rejection("quad.obj", kCubeVertices + "f 1 3 4 2\n");
  EXPECT_NE(e.find("face 0 has 4 vertices; the surface must be triangulated"), std::string::npos)
      << e;
}

TEST(SurfaceMesh, UnknownFormatAndUnreadableFileAreRejected) {
  EXPECT_NE(rejection("cube.xyz", "1 2 3").find("unknown surface format \".xyz\""),
            std::string::npos);
  EXPECT_NE(rejection("broken.stl", "solid x\n facet garbage\n").find("broken.stl: "),
            std::string::npos);
  EXPECT_NE(rejection("empty.obj", "v 0 0 0\n").find("empty.obj: holds no triangles"),
            std::string::npos);
}
