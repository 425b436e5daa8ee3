#pragma once
// Sinks for the transcription's single assembly code path (hermite_simpson_defects.cpp,
// hermite_simpson_compressed.cpp): the pattern pass records positions, the value pass adds
// each contribution into its deduplicated slot, in the same order.
#include <map>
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

// Unique (row, column) entries of `rc` in order, and for each contribution its entry.
inline void dedupe(const std::vector<std::pair<int, int>>& rc, std::vector<int>& rows, std::vector<int>& cols,
                   std::vector<int>& slot) {
  std::map<std::pair<int, int>, int> index;
  for (const auto& p : rc) index.emplace(p, 0);
  rows.clear(), cols.clear();
  int k = 0;
  for (auto& [p, i] : index) i = k++, rows.push_back(p.first), cols.push_back(p.second);
  slot.clear();
  for (const auto& p : rc) slot.push_back(index[p]);
}

}  // namespace lunarsite
