#pragma once
// Node adjacency of a HexMesh shared by its smoothers and optimisers: hexes around each node,
// hex-edge neighbours, and a greedy colouring for deterministic parallel Gauss-Seidel sweeps.
#include <array>
#include <cstdint>
#include <vector>

#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

// The 12 edges of a VTK hexahedron.
inline constexpr std::array<std::array<int, 2>, 12> kHexEdges = {
    {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

// Compressed rows: the items of row v are [offsets[v], offsets[v + 1]).
struct Csr {
  std::vector<std::uint32_t> offsets, items;
  std::size_t size(std::uint32_t v) const { return offsets[v + 1] - offsets[v]; }
  const std::uint32_t* begin(std::uint32_t v) const { return items.data() + offsets[v]; }
  const std::uint32_t* end(std::uint32_t v) const { return items.data() + offsets[v + 1]; }
};

// Per node, its hexes in ascending order. O(#hexes).
Csr node_hexes(const HexMesh& mesh);
// Per node, its hex-edge neighbours, ascending. O(#hexes).
Csr node_neighbours(const HexMesh& mesh, const Csr& hexes_of);
// Greedy colouring of the nodes with movable[v] set, in index order: two nodes sharing a hex get
// different colours. Each class lists its nodes ascending. O(#movable * hexes per node * 8).
std::vector<std::vector<std::uint32_t>> colour_classes(const HexMesh& mesh, const Csr& hexes_of,
                                                       const std::vector<char>& movable);

}  // namespace dualblock
