#include "dualblock/hex/edge_counts.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

namespace dualblock {

namespace {

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];  // path halving
    x = parent[x];
  }
  return x;
}

void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  // The smaller root wins so the classes do not depend on the order of the unions.
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

}  // namespace

std::vector<double> straight_edge_lengths(const BlockStructure& blocks) {
  std::vector<double> lengths(blocks.edges.size(), 0.0);
  for (std::size_t e = 0; e < blocks.edges.size(); ++e) {
    const auto& n = blocks.edges[e].nodes;
    if (n[0] < blocks.nodes.size() && n[1] < blocks.nodes.size())
      lengths[e] = norm(blocks.nodes[n[1]].position - blocks.nodes[n[0]].position);
  }
  return lengths;
}

Expected<std::vector<std::array<std::uint32_t, 12>>> block_edge_indices(const BlockStructure& blocks) {
  // Sorted (min node, max node) -> edge index, for binary search.
  std::vector<std::pair<std::array<std::uint32_t, 2>, std::uint32_t>> keys;
  keys.reserve(blocks.edges.size());
  for (std::uint32_t e = 0; e < blocks.edges.size(); ++e) {
    const auto& n = blocks.edges[e].nodes;
    keys.push_back({{std::min(n[0], n[1]), std::max(n[0], n[1])}, e});
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::array<std::uint32_t, 12>> out(blocks.blocks.size());
  for (std::uint32_t b = 0; b < blocks.blocks.size(); ++b) {
    const Block& block = blocks.blocks[b];
    for (int k = 0; k < 12; ++k) {
      const std::uint32_t u = block.nodes[kBlockAxisEdges[k][0]], v = block.nodes[kBlockAxisEdges[k][1]];
      if (u == v)
        return input_error(fmt::format("block {}: corners {} and {} are the same primal node {}: the block is collapsed",
                                       b, kBlockAxisEdges[k][0], kBlockAxisEdges[k][1], u));
      const std::array<std::uint32_t, 2> key{std::min(u, v), std::max(u, v)};
      auto it = std::lower_bound(keys.begin(), keys.end(), key,
                                 [](const auto& a, const std::array<std::uint32_t, 2>& k2) { return a.first < k2; });
      if (it == keys.end() || it->first != key)
        return internal_error(fmt::format("block {}: its edge ({}, {}) is missing from the block edges", b, u, v));
      out[b][k] = it->second;
    }
  }
  return out;
}

Expected<EdgeCounts> compute_edge_counts(const BlockStructure& blocks, const std::vector<double>& edge_lengths,
                                         const EdgeCountOptions& options) {
  if (options.size.has_value() == options.cells.has_value())
    return Error{ErrorKind::usage, "edge counts: give exactly one of a cell size or a cell count"};
  if (options.cells && *options.cells == 0) return Error{ErrorKind::usage, "edge counts: the cell count must be at least 1"};
  if (options.size && !(std::isfinite(*options.size) && *options.size > 0))
    return Error{ErrorKind::usage, fmt::format("edge counts: the cell size must be positive and finite, not {}", *options.size)};
  if (edge_lengths.size() != blocks.edges.size())
    return internal_error(fmt::format("edge counts: {} edge lengths for {} block edges", edge_lengths.size(), blocks.edges.size()));

  auto per_block = block_edge_indices(blocks);
  if (!per_block.ok()) return per_block.error();

  const std::uint32_t m = static_cast<std::uint32_t>(blocks.edges.size());
  std::vector<std::uint32_t> parent(m);
  std::iota(parent.begin(), parent.end(), 0u);
  for (const auto& edges : *per_block)
    for (int axis = 0; axis < 3; ++axis)
      for (int k = 1; k < 4; ++k) unite(parent, edges[4 * axis], edges[4 * axis + k]);

  EdgeCounts out;
  out.chord.assign(m, 0);
  out.count.assign(m, 1);
  std::vector<std::uint32_t> chord_of_root(m, UINT32_MAX);
  for (std::uint32_t e = 0; e < m; ++e) {
    const std::uint32_t r = find_root(parent, e);
    if (chord_of_root[r] == UINT32_MAX) chord_of_root[r] = out.num_chords++;
    out.chord[e] = chord_of_root[r];
  }
  std::vector<std::uint32_t> chord_count(out.num_chords, 1);
  if (options.cells) {
    std::fill(chord_count.begin(), chord_count.end(), *options.cells);
  } else {
    std::vector<double> sum(out.num_chords, 0.0);
    std::vector<std::uint32_t> members(out.num_chords, 0);
    for (std::uint32_t e = 0; e < m; ++e) {
      sum[out.chord[e]] += edge_lengths[e];
      ++members[out.chord[e]];
    }
    for (std::uint32_t c = 0; c < out.num_chords; ++c) {
      const double cells = std::round(sum[c] / members[c] / *options.size);
      // Clamp before converting: a tiny size must not overflow (generate_hex_mesh bounds the total).
      chord_count[c] = static_cast<std::uint32_t>(std::clamp(cells, 1.0, 1e9));
    }
  }
  for (std::uint32_t e = 0; e < m; ++e) out.count[e] = chord_count[out.chord[e]];
  return out;
}

}  // namespace dualblock
