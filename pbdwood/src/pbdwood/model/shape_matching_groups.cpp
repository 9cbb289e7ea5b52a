#include "pbdwood/model/shape_matching_groups.hpp"

#include <algorithm>

namespace pbdwood {

void layout_multipliers(ShapeMatchingGroups& groups) {
  const std::vector<int>& colours = groups.colour_offsets;
  groups.lambda_block.assign(groups.size(), 0);
  groups.lambda_lane.assign(groups.size(), 0);
  int blocks = 0;
  for (std::size_t c = 0; c + 1 < colours.size(); ++c)
    for (int g0 = colours[c]; g0 < colours[c + 1]; g0 += kWideGroupBatch) {
      const int g1 = std::min(g0 + kWideGroupBatch, colours[c + 1]);
      int slots = 0;
      for (int g = g0; g < g1; ++g) {
        groups.lambda_block[g] = blocks;
        groups.lambda_lane[g] = static_cast<unsigned char>(g - g0);
        slots = std::max(slots, groups.offsets[g + 1] - groups.offsets[g]);
      }
      blocks += slots;
    }
  groups.lambda.assign(blocks, MultiplierBlock{});
}

}  // namespace pbdwood
