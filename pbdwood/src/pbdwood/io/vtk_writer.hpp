#pragma once
// ParaView output: one .vtp per frame (particles as vertices, rods as polylines over the same
// points) and a series.pvd that lists them with their times.
//
// The files follow the VTK XML formats (https://docs.vtk.org/en/latest/design_documents/
// VTKFileFormats.html), written here without VTK:
//  - .vtp: a VTKFile of type "PolyData", version 1.0, with byte_order set to the machine's
//    and header_type="UInt64". Every array is stored in the AppendedData section as raw binary
//    (encoding="raw", no compression): an 8-byte unsigned byte count, then the values. The
//    DataArray's offset is the position of that count after the '_' that opens the section.
//    Raw rather than base64: a third smaller and nothing to encode; VTK's readers (ParaView,
//    VisIt, meshio) take both. Points and point data are Float64; cells are the VTK 9 pair of
//    Int64 arrays "connectivity" (point ids, cell after cell) and "offsets" (one past the last
//    id of each cell), which is what vtkXMLPolyDataWriter writes.
//  - .pvd: a VTKFile of type "Collection" with one DataSet (timestep, part 0, file) per frame.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "pbdwood/model/model.hpp"
#include "pbdwood/solver/fracture.hpp"

namespace pbdwood {

/// A point data array: `values` is components x |points|, column i holding point i's tuple.
struct VtpArray {
  std::string name;
  Eigen::MatrixXd values;
};

/// Cells as VTK stores them: the point ids of cell c are connectivity[offsets[c-1] .. offsets[c])
/// (offsets[-1] read as 0).
struct VtpCells {
  std::vector<std::int64_t> connectivity;
  std::vector<std::int64_t> offsets;

  void add(std::span<const std::int64_t> point_ids) {
    connectivity.insert(connectivity.end(), point_ids.begin(), point_ids.end());
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
  }
  std::size_t size() const { return offsets.size(); }
};

/// Poly data with vertex and line cells and point data.
struct VtpPolyData {
  Eigen::Matrix3Xd points;  ///< 3 x |points| [m]
  VtpCells verts;
  VtpCells lines;
  std::vector<VtpArray> point_data;
};

/// Writes `data` to `file` as described above. Throws std::invalid_argument if an array's column
/// count differs from the number of points, a cell list is inconsistent (offsets decreasing or
/// not ending at the connectivity's size) or a point id is out of range, and std::runtime_error
/// (naming the file) if the file cannot be written.
void write_vtp(const std::filesystem::path& file, const VtpPolyData& data);

/// What a frame holds: the particles (points; one vertex cell each), the rods (one polyline each,
/// over the rod's chain of particles) and per particle the Float64 arrays displacement (3),
/// velocity (3), strain_fibre_frame and stress_fibre_frame (6, Voigt L, R, T, RT, LT, LR,
/// engineering shear, of the shape-matching group centred on the particle; zero for particles
/// that centre no group), stress_along_fibre, failure_index, critical_mode, with fracture damage
/// and failed_mode (group_state_arrays), and inverse_mass (1).
VtpPolyData frame_poly_data(const Model& model, const Fracture* fracture = nullptr);

/// Per particle (columns), the state of the shape-matching group centred on it, zero where it
/// centres none: strain_fibre_frame, stress_fibre_frame (6, Voigt as above), stress_along_fibre
/// (1, signed, tension > 0), failure_index (4, group_failure.hpp) and critical_mode (1). With a
/// fracture, the criterion as its last update evaluated it, and also damage (2: fibre tension,
/// matrix tension; Fracture::group_damage, 1 where cut through) and failed_mode (1: the modes
/// whose band the group belongs to, as bits, 1 fibre tension, 2 matrix tension; 0 intact).
std::vector<VtpArray> group_state_arrays(const Model& model, const Fracture* fracture = nullptr);

/// write_vtp(file, frame_poly_data(model, fracture)).
void write_vtp(const std::filesystem::path& file, const Model& model,
               const Fracture* fracture = nullptr);

class PvdSeries {
 public:
  void add(double time, const std::string& relative_file) {
    m_entries.push_back({time, relative_file});
  }
  /// Throws std::runtime_error (naming the file) if it cannot be written.
  void write(const std::filesystem::path& file) const;

 private:
  struct Entry {
    double time;
    std::string file;
  };
  std::vector<Entry> m_entries;
};

}  // namespace pbdwood
