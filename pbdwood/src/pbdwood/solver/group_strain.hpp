#pragma once
// Strain and stress of every shape-matching group in its fibre frame, for output and for a
// failure criterion.
#include "pbdwood/model/model.hpp"
#include "wood/material.hpp"

namespace pbdwood {

/// Small (co-rotated) strain of group g in the fibre frame, Voigt [L,R,T,RT,LT,LR] with
/// engineering shear: eps = Q0^T (sym(R^T F) - I) Q0, F the group's least-squares deformation
/// gradient and R its rotation. A group whose members at rest span fewer than three directions
/// (what a crossing of cuts can leave of it) measures no strain along the others: F there is R.
wood::Vector6d group_strain(const Model& model, int g);

}  // namespace pbdwood
