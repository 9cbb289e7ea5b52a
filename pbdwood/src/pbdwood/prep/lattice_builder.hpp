#pragma once
// Builds a model from a box scene: particles on a regular (optionally jittered) lattice aligned
// with the fibre frame, one shape-matching group per particle with its face and edge neighbours,
// rods along the lattice lines in L, and the handles of the scene's supports and loads.
// Mesh filling (mesh/) builds the same Model from an irregular sampling; nothing downstream of it
// depends on the lattice.
#include "pbdwood/model/model.hpp"
#include "pbdwood/prep/model_assembly.hpp"
#include "pbdwood/solver/numerics.hpp"
#include "wood/scene.hpp"

namespace pbdwood {

/// Throws wood::SceneError (file: key: problem) for a region that selects no particle, a
/// geometry this builder cannot fill, or a spacing coarser than the box.
Model build_lattice_model(const wood::Scene& scene, const Numerics& numerics);

}  // namespace pbdwood
