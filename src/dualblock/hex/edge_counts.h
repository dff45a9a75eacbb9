#pragma once
// Edge discretisation of a BlockStructure: one cell count per block edge, equal on the opposite
// edges of every block face, so that the structured grids of neighbouring blocks match.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "dualblock/blocks/block_structure.h"
#include "dualblock/core/error.h"

namespace dualblock {

// The 12 edges of a hex in VTK corner order, grouped by block-local axis: edges 0-3 run along i
// (corner 0 to 1 and its parallels), 4-7 along j (0 to 3), 8-11 along k (0 to 4). Each pair is
// oriented the way its axis increases.
inline constexpr std::array<std::array<int, 2>, 12> kBlockAxisEdges = {{{0, 1}, {3, 2}, {4, 5}, {7, 6},
                                                                        {0, 3}, {1, 2}, {4, 7}, {5, 6},
                                                                        {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

struct EdgeCountOptions {
  // Exactly one of them: a target cell size (count = max(1, round(mean chord edge length / size)))
  // or a fixed count for every edge.
  std::optional<double> size;
  std::optional<std::uint32_t> cells;
};

struct EdgeCounts {
  std::vector<std::uint32_t> count;  // per BlockStructure::edges, >= 1
  std::vector<std::uint32_t> chord;  // per BlockStructure::edges: its chord, numbered by first edge
  std::uint32_t num_chords = 0;
};

// The straight length of every block edge (#edges). O(#edges).
std::vector<double> straight_edge_lengths(const BlockStructure& blocks);

// Chords: the classes of the relation "opposite edges of a block face" (union-find over the 4
// parallel edges of each block axis); every edge of a chord gets the same count.
// edge_lengths: #edges, the length each edge will have in the mesh (arc length on curves).
// Errors: both or neither of size/cells, cells 0, size not positive and finite, edge_lengths of
// the wrong size, a block edge that BlockStructure::edges lacks (names the block and its corners).
// Cost: O(#blocks + #edges log #edges).
Expected<EdgeCounts> compute_edge_counts(const BlockStructure& blocks, const std::vector<double>& edge_lengths,
                                         const EdgeCountOptions& options);

// The index into blocks.edges of every block's 12 edges (kBlockAxisEdges order), or an error
// naming the block whose edge is missing or collapsed. O(#blocks log #edges).
Expected<std::vector<std::array<std::uint32_t, 12>>> block_edge_indices(const BlockStructure& blocks);

}  // namespace dualblock
