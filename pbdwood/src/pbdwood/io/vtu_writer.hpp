#pragma once
// The Voronoi fracture mesh for ParaView: one .vtu (VTK XML UnstructuredGrid) per frame, each
// cell of the mesh one VTK_POLYHEDRON (type 42) over its own points.
//
// The file is laid out as the .vtp files are (vtk_writer.hpp: version 1.0, UInt64 headers, raw
// appended Float64 points and data, Int64 cell arrays). A polyhedron is given, besides its points
// (connectivity, offsets; types = 42), by its faces: the Int64 stream "faces" holds, cell after
// cell, the number of faces and then each face as its point count and point ids; "faceoffsets"
// holds one past the end of each cell's part of that stream (VTK's vtkXMLUnstructuredGridWriter
// layout, https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html#unstructuredgrid).
#include <filesystem>
#include <vector>

#include "pbdwood/io/vtk_writer.hpp"
#include "pbdwood/model/fracture_mesh.hpp"
#include "pbdwood/solver/crack_surface.hpp"

namespace pbdwood {

/// VTK's cell type of a polyhedron (vtkCellType.h: VTK_POLYHEDRON = 42).
inline constexpr unsigned char kVtkPolyhedron = 42;
/// VTK's cell type of a triangle (vtkCellType.h: VTK_TRIANGLE = 5).
inline constexpr unsigned char kVtkTriangle = 5;

/// Writes `mesh` with its vertices at `points` (3 x V: rest_vertices, or skinned) to `file`: one
/// polyhedron per cell, its faces the cell's triangles. Cell data: "cell_id" (Int64, the cell's
/// particle), then `cell_data` (each k x cells, Float64). Throws std::invalid_argument for arrays
/// of the wrong size and std::runtime_error (naming the file) if it cannot be written.
void write_fracture_vtu(const std::filesystem::path& file, const FractureMesh& mesh,
                        const Eigen::Matrix3Xd& points, const std::vector<VtpArray>& cell_data);

/// Writes the open surface of the fracture mesh moved to `points` (3 x V, skin_fracture_mesh) as
/// an UnstructuredGrid .vtu of triangles: those whose `faces` state (CrackSurface::faces) is
/// face_surface or face_crack, with the cell data cell_id (Int64, the particle whose cell holds
/// the triangle) and crack (Float64: 1 on a crack's faces, 0 on the solid's surface). Throws
/// std::invalid_argument on sizes that do not match the mesh, std::runtime_error (naming the
/// file) if it cannot be written.
void write_surface_vtu(const std::filesystem::path& file, const FractureMesh& mesh,
                       const Eigen::Matrix3Xd& points, const std::vector<FaceState>& faces);

}  // namespace pbdwood
