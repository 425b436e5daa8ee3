#pragma once
// Sinks for the transcription's single assembly code path (hermite_simpson_defects.cpp,
// hermite_simpson_compressed.cpp): the pattern pass records positions, the value pass adds
// each contribution into its deduplicated slot, in the same order.
#include <algorithm>
#include <cstddef>
#include <stdexcept>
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
// Bucketed by row (a counting sort), each row's few columns sorted and searched: this runs for
// every transcription built (each mesh round). A std::map's node allocations had cost 3 % of a
// refined reach solve, a sort of all pairs 1.8 %.
inline void dedupe(const std::vector<std::pair<int, int>>& rc, std::vector<int>& rows, std::vector<int>& cols,
                   std::vector<int>& slot) {
  int nr = 0;
  for (const auto& [r, c] : rc) {
    if (r < 0) throw std::invalid_argument("dedupe: negative row");
    nr = std::max(nr, r + 1);
  }
  std::vector<std::size_t> start(static_cast<std::size_t>(nr) + 1, 0);
  for (const auto& e : rc) ++start[static_cast<std::size_t>(e.first) + 1];
  for (std::size_t r = 0; r < static_cast<std::size_t>(nr); ++r) start[r + 1] += start[r];
  std::vector<int> bucket(rc.size());
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (const auto& [r, c] : rc) bucket[fill[static_cast<std::size_t>(r)]++] = c;
  }
  rows.clear(), cols.clear();
  std::vector<std::size_t> first(static_cast<std::size_t>(nr) + 1, 0);  // each row's unique entries
  for (std::size_t r = 0; r < static_cast<std::size_t>(nr); ++r) {
    first[r] = cols.size();
    const auto b = bucket.begin() + static_cast<std::ptrdiff_t>(start[r]);
    const auto e = bucket.begin() + static_cast<std::ptrdiff_t>(start[r + 1]);
    std::sort(b, e);
    const auto last = std::unique(b, e);
    for (auto it = b; it != last; ++it) rows.push_back(static_cast<int>(r)), cols.push_back(*it);
  }
  first[static_cast<std::size_t>(nr)] = cols.size();
  slot.resize(rc.size());
  for (std::size_t i = 0; i < rc.size(); ++i) {
    const auto r = static_cast<std::size_t>(rc[i].first);
    const auto b = cols.begin() + static_cast<std::ptrdiff_t>(first[r]);
    const auto e = cols.begin() + static_cast<std::ptrdiff_t>(first[r + 1]);
    slot[i] = static_cast<int>(std::lower_bound(b, e, rc[i].second) - cols.begin());
  }
}

}  // namespace lunarsite
