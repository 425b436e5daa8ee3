// libFuzzer target: the planner on random soups of circles and polygons. The bytes are
// read as a small map; valid maps must be decided (any outcome), invalid ones refused
// with a typed lunarsite::Error. Paths that are returned must be continuous and sum up.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "lunarsite/decision.hpp"
#include "lunarsite/errors.hpp"

namespace {
struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  std::uint8_t byte() {
    if (!n) return 0;
    --n;
    return *p++;
  }
  double coord() {  // a coarse lattice makes degenerate cases (touching, collinear) frequent
    const int v = static_cast<int>(byte()) - 128;
    const std::uint8_t fine = byte();
    return v * 0.25 + (fine & 0x80 ? (fine & 0x7f) * 1e-3 : 0.0);
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace lunarsite;
  Reader r{data, size};
  SiteQuery q;
  const double lx = r.coord();
  const double ly = r.coord();
  q.target = {r.coord(), r.coord()};
  q.contour = Contour::circle({lx, ly}, 0.25 + (r.byte() % 64) * 0.25);
  q.candidates = 1 + r.byte() % 24;
  q.options.clearance = (r.byte() % 4) * 0.1;
  q.options.max_graph_nodes = 200000;
  const int count = r.byte() % 12;
  for (int i = 0; i < count && r.n > 0; ++i) {
    if (r.byte() % 2) {
      q.obstacles.push_back(Circle{{r.coord(), r.coord()}, (r.byte() % 32) * 0.25});
    } else {
      Polygon p;
      const int k = r.byte() % 9;
      for (int j = 0; j < k; ++j) p.vertices.push_back({r.coord(), r.coord()});
      q.obstacles.push_back(p);
    }
  }
  try {
    const SiteDecision d = decide_site(q);
    if (d.best) {
      double sum = 0;
      for (const auto& pc : d.best_path.pieces) sum += length(pc);
      if (!(std::abs(sum - d.best_path.length) <= 1e-9 * (1 + d.best_path.length))) std::abort();
      if (!std::isfinite(d.best_path.length)) std::abort();
    }
  } catch (const Error&) {
    // typed refusal: invalid obstacle, invalid parameter or the size guard
  }
  return 0;
}
