#include "lunarsite/nlp/kkt_layout.hpp"

#include <cstddef>

namespace lunarsite {

std::vector<int> ipopt_kkt_stages(const NlpProblem& problem, int* middle) {
  std::vector<int> vs, cs;
  int mid = -1;
  if (!(middle ? problem.split_stages(vs, cs, mid) : problem.stages(vs, cs))) return {};
  if (middle) *middle = mid;
  const auto n = static_cast<std::size_t>(problem.num_variables());
  const auto m = static_cast<std::size_t>(problem.num_constraints());
  if (vs.size() != n || cs.size() != m) return {};
  std::vector<double> zl(n), zu(n), gl(m), gu(m);
  problem.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  std::vector<int> out, slacks, eq, ineq;
  for (std::size_t i = 0; i < n; ++i)
    if (zl[i] != zu[i]) out.push_back(vs[i]);
  for (std::size_t r = 0; r < m; ++r) (gl[r] == gu[r] ? eq : ineq).push_back(cs[r]);
  out.insert(out.end(), ineq.begin(), ineq.end());  // slacks
  out.insert(out.end(), eq.begin(), eq.end());
  out.insert(out.end(), ineq.begin(), ineq.end());
  return out;
}

}  // namespace lunarsite
