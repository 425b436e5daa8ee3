#pragma once
// Sinks for the transcription's single assembly code path (hermite_simpson_defects.cpp,
// hermite_simpson_compressed.cpp): the pattern pass records positions, the value pass adds
// each contribution into its deduplicated slot, in the same order.
#include <algorithm>
#include <utility>
#include <vector>

namespace lunarsite {

struct PatternSink {
  std::vector<std::pair<int, int>> rc;
  void add(int r, int c, double) { rc.emplace_back(r, c); }
};

struct ValueSink {
  double* out;
  const std::vector<int>* slot;
  std::size_t cursor = 0;
  void add(int, int, double v) { out[(*slot)[cursor++]] += v; }
};

// Unique (row, column) entries of `rc` in increasing order, and for each contribution its entry.
// Sorted vectors and binary search, not a std::map: this runs for every transcription built (each
// mesh round), and the map's node allocations had cost 3 % of a refined reach solve.
inline void dedupe(const std::vector<std::pair<int, int>>& rc, std::vector<int>& rows, std::vector<int>& cols,
                   std::vector<int>& slot) {
  std::vector<std::pair<int, int>> u(rc);
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end()), u.end());
  rows.resize(u.size()), cols.resize(u.size());
  for (std::size_t k = 0; k < u.size(); ++k) rows[k] = u[k].first, cols[k] = u[k].second;
  slot.resize(rc.size());
  for (std::size_t i = 0; i < rc.size(); ++i)
    slot[i] = static_cast<int>(std::lower_bound(u.begin(), u.end(), rc[i]) - u.begin());
}

}  // namespace lunarsite
