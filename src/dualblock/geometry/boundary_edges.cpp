#include "dualblock/geometry/boundary_edges.h"

#include <algorithm>
#include <tuple>

namespace dualblock {

std::optional<std::size_t> BoundaryEdges::find(VertexId a, VertexId b) const {
  if (b < a) std::swap(a, b);
  const std::array<VertexId, 2> key{a, b};
  const auto less = [](const std::array<VertexId, 2>& x, const std::array<VertexId, 2>& y) {
    return std::tie(x[0].value, x[1].value) < std::tie(y[0].value, y[1].value);
  };
  const auto it = std::lower_bound(edges.begin(), edges.end(), key, less);
  if (it == edges.end() || (*it)[0] != a || (*it)[1] != b) return std::nullopt;
  return static_cast<std::size_t>(it - edges.begin());
}

BoundaryEdges build_boundary_edges(const TetMesh& mesh) {
  struct Entry {
    std::uint32_t a, b, face, local;
  };
  const std::size_t nf = mesh.num_boundary_faces();
  std::vector<Entry> entries;
  entries.reserve(3 * nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto v = mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)));
    for (std::uint32_t i = 0; i < 3; ++i) {
      std::uint32_t a = v[i].value, b = v[(i + 1) % 3].value;
      if (b < a) std::swap(a, b);
      entries.push_back({a, b, static_cast<std::uint32_t>(f), i});
    }
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) {
    return std::tie(x.a, x.b, x.face, x.local) < std::tie(y.a, y.b, y.face, y.local);
  });

  BoundaryEdges result;
  result.face_edges.assign(nf, {0, 0, 0});
  result.faces.reserve(entries.size());
  result.offsets.push_back(0);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (i == 0 || entries[i].a != entries[i - 1].a || entries[i].b != entries[i - 1].b) {
      if (i > 0) result.offsets.push_back(static_cast<std::uint32_t>(result.faces.size()));
      result.edges.push_back({VertexId(entries[i].a), VertexId(entries[i].b)});
    }
    result.faces.push_back(BoundaryFaceId(entries[i].face));
    result.face_edges[entries[i].face][entries[i].local] = static_cast<std::uint32_t>(result.edges.size() - 1);
  }
  if (!entries.empty()) result.offsets.push_back(static_cast<std::uint32_t>(result.faces.size()));
  return result;
}

}  // namespace dualblock
