#include "dualblock/hex/hex_adjacency.h"

#include <algorithm>

namespace dualblock {

Csr node_hexes(const HexMesh& mesh) {
  Csr c;
  c.offsets.assign(mesh.points.size() + 1, 0);
  for (const auto& h : mesh.hexes)
    for (std::uint32_t v : h) ++c.offsets[v + 1];
  for (std::size_t i = 1; i < c.offsets.size(); ++i) c.offsets[i] += c.offsets[i - 1];
  c.items.resize(c.offsets.back());
  std::vector<std::uint32_t> fill(c.offsets.begin(), c.offsets.end() - 1);
  for (std::uint32_t h = 0; h < mesh.hexes.size(); ++h)
    for (std::uint32_t v : mesh.hexes[h]) c.items[fill[v]++] = h;  // hexes ascending per node
  return c;
}

Csr node_neighbours(const HexMesh& mesh, const Csr& hexes_of) {
  Csr c;
  c.offsets.assign(mesh.points.size() + 1, 0);
  std::vector<std::uint32_t> scratch;
  for (std::uint32_t v = 0; v < mesh.points.size(); ++v) {
    scratch.clear();
    for (const std::uint32_t* h = hexes_of.begin(v); h != hexes_of.end(v); ++h) {
      const auto& hex = mesh.hexes[*h];
      for (const auto& e : kHexEdges) {
        if (hex[e[0]] == v) scratch.push_back(hex[e[1]]);
        if (hex[e[1]] == v) scratch.push_back(hex[e[0]]);
      }
    }
    std::sort(scratch.begin(), scratch.end());
    scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
    c.items.insert(c.items.end(), scratch.begin(), scratch.end());
    c.offsets[v + 1] = static_cast<std::uint32_t>(c.items.size());
  }
  return c;
}

std::vector<std::vector<std::uint32_t>> colour_classes(const HexMesh& mesh, const Csr& hexes_of,
                                                       const std::vector<char>& movable) {
  std::vector<std::uint32_t> colour(mesh.points.size(), UINT32_MAX);
  std::vector<std::vector<std::uint32_t>> classes;
  std::vector<std::uint32_t> used_by;  // colour -> last node that saw it taken
  for (std::uint32_t v = 0; v < mesh.points.size(); ++v) {
    if (!movable[v]) continue;
    for (const std::uint32_t* h = hexes_of.begin(v); h != hexes_of.end(v); ++h)
      for (std::uint32_t w : mesh.hexes[*h])
        if (colour[w] != UINT32_MAX) used_by[colour[w]] = v;
    std::uint32_t c = 0;
    while (c < used_by.size() && used_by[c] == v) ++c;
    if (c == used_by.size()) {
      used_by.push_back(UINT32_MAX);
      classes.emplace_back();
    }
    colour[v] = c;
    classes[c].push_back(v);
  }
  return classes;
}

}  // namespace dualblock
