#include "lunarsite/graph/dijkstra.hpp"

#include <functional>
#include <string>

#include "lunarsite/errors.hpp"
#include <queue>
#include <utility>

namespace lunarsite {

ShortestPaths dijkstra(const CsrGraph& g, std::uint32_t source) {
  const std::size_t n = g.vertex_count();
  ShortestPaths sp;
  sp.distance.assign(n, std::numeric_limits<double>::infinity());
  sp.pred_edge.assign(n, ShortestPaths::kNone);
  sp.pred_vertex.assign(n, ShortestPaths::kNone);
  if (source >= n) return sp;
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  std::vector<char> done(n, 0);
  sp.distance[source] = 0.0;
  heap.push({0.0, source});
  while (!heap.empty()) {
    const auto [d, u] = heap.top();
    heap.pop();
    if (done[u]) continue;
    done[u] = 1;
    for (std::uint32_t e = g.offset[u]; e < g.offset[u + 1]; ++e) {
      const std::uint32_t v = g.target[e];
      const double nd = d + g.weight[e];
      if (nd < sp.distance[v]) {
        sp.distance[v] = nd;
        sp.pred_edge[v] = e;
        sp.pred_vertex[v] = u;
        heap.push({nd, v});
      }
    }
  }
  return sp;
}

CsrGraph make_csr(std::size_t vertex_count, const std::vector<std::uint32_t>& from,
                  const std::vector<std::uint32_t>& to, const std::vector<double>& weight,
                  std::vector<std::uint32_t>* edge_index) {
  if (from.size() != to.size() || from.size() != weight.size())
    throw InvalidParameter("edges", "from, to and weight must have the same length");
  for (std::size_t i = 0; i < from.size(); ++i) {
    if (from[i] >= vertex_count || to[i] >= vertex_count)
      throw InvalidParameter("edges", "edge " + std::to_string(i) + " names a vertex outside the graph");
    if (!(weight[i] >= 0.0)) throw InvalidParameter("edges", "edge " + std::to_string(i) + " has a negative or NaN weight");
  }
  CsrGraph g;
  g.offset.assign(vertex_count + 1, 0);
  for (std::uint32_t f : from) ++g.offset[f + 1];
  for (std::size_t i = 0; i < vertex_count; ++i) g.offset[i + 1] += g.offset[i];
  std::vector<std::uint32_t> fill(g.offset.begin(), g.offset.end() - 1);
  g.target.resize(from.size());
  g.weight.resize(from.size());
  if (edge_index) edge_index->resize(from.size());
  for (std::size_t i = 0; i < from.size(); ++i) {
    const std::uint32_t slot = fill[from[i]]++;
    g.target[slot] = to[i];
    g.weight[slot] = weight[i];
    if (edge_index) (*edge_index)[i] = slot;
  }
  return g;
}

}  // namespace lunarsite
