#pragma once
// The parallel Gauss-Seidel sweep over a coloured constraint array (build/colouring.hpp): the
// colours one after the other, the chunks of a colour shared out between the threads.
#include <algorithm>
#include <vector>

namespace pbdwood {

/// Calls project(first, last) on consecutive chunks of `chunk` constraints of each colour
/// [offsets[c], offsets[c + 1]), colour after colour. Call it from inside an OpenMP parallel
/// region: each colour is one static worksharing loop (with its closing barrier), so a thread
/// gets the same contiguous share of every colour, and the chunks start at the colour's first
/// constraint whatever the thread count (a chunk is computed alike on 1 or 2 threads).
template <class Project>
void sweep_colours(const std::vector<int>& offsets, int chunk, Project&& project) {
  for (std::size_t c = 0; c + 1 < offsets.size(); ++c) {
    const int first = offsets[c], last = offsets[c + 1];
#pragma omp for schedule(static)
    for (int k = first; k < last; k += chunk) project(k, std::min(last, k + chunk));
  }
}

}  // namespace pbdwood
