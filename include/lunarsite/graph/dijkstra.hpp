#pragma once
/// @file graph/dijkstra.hpp
/// Single-source shortest paths on a directed graph with non-negative edge lengths
/// (Dijkstra 1959), with a binary heap and lazy deletion: O((V + E) log V).
#include <cstdint>
#include <limits>
#include <vector>

namespace lunarsite {

/// A directed graph in compressed-sparse-row form.
struct CsrGraph {
  std::vector<std::uint32_t> offset;  ///< size V + 1; edges of u are [offset[u], offset[u+1])
  std::vector<std::uint32_t> target;  ///< head of each edge
  std::vector<double> weight;         ///< length of each edge, >= 0
  std::size_t vertex_count() const { return offset.empty() ? 0 : offset.size() - 1; }
};

struct ShortestPaths {
  std::vector<double> distance;          ///< +inf where unreachable
  std::vector<std::uint32_t> pred_edge;  ///< edge index into the CSR arrays; kNone at the source
  std::vector<std::uint32_t> pred_vertex;
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
};

/// Shortest paths from `source`. Ties are broken by the lower vertex id, so the
/// result is deterministic.
ShortestPaths dijkstra(const CsrGraph& g, std::uint32_t source);

/// Builds a CSR graph from edge triplets (from, to, weight); edge order within a
/// vertex follows input order. Returns, in `edge_index`, where each input edge went.
/// Throws InvalidParameter for an edge outside the graph or a negative or NaN weight.
CsrGraph make_csr(std::size_t vertex_count, const std::vector<std::uint32_t>& from,
                  const std::vector<std::uint32_t>& to, const std::vector<double>& weight,
                  std::vector<std::uint32_t>* edge_index = nullptr);

}  // namespace lunarsite
