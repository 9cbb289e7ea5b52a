#pragma once
// Reads a sampled fibre field (fibre_samples.hpp) from a file:
//  - CSV (.csv): a header row naming the columns, then one sample per row. Columns x, y, z (the
//    position, in file units), Lx, Ly, Lz (the grain) and optionally Rx, Ry, Rz (the radial axis);
//    any order, other columns ignored. Blank lines and lines starting with '#' are skipped.
//  - legacy VTK (.vtk, ASCII): any dataset's POINTS, and POINT_DATA vectors named L and optionally
//    R (VECTORS sections, or 3-component arrays of a FIELD). Cells and other arrays are skipped.
// Without R in the file, R is the part of the scene's reference direction normal to L.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "wood/fibre_samples.hpp"

namespace wood {

struct FibreFileOptions {
  double scale = 1;  ///< metres per file unit of the positions
  /// R where the file has none: R = normalise(r - (r.L) L) per sample.
  std::optional<Eigen::Vector3d> radial_reference;
};

/// Largest |L.R| accepted for a sample (after normalisation): R within 5.7 degrees of the plane
/// normal to L. Measured frames carry noise and are orthogonalised (R - (R.L) L); a larger
/// cosine means the columns do not hold a frame (swapped or mislabelled).
constexpr double kFibreFrameCosine = 0.1;

/// Throws wood::SceneError "<where><file>[ line N]: <problem>" for an unreadable file, an unknown
/// extension, a missing column or section, R in both the file and the options, a malformed or
/// non-finite number, a zero L or R, an R not normal to L (kFibreFrameCosine), no R and no
/// reference (or a reference along some L), or a file with no samples.
std::shared_ptr<const FibreSamples> read_fibre_file(const std::filesystem::path& file,
                                                    const FibreFileOptions& options,
                                                    const std::string& where);

}  // namespace wood
