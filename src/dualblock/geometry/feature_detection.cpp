#include "dualblock/geometry/feature_detection.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dualblock/geometry/boundary_edges.h"

namespace dualblock {

std::vector<int> detect_surface_labels(const TetMesh& mesh, const FeatureDetectionOptions& options) {
  const std::size_t nf = mesh.num_boundary_faces();
  const BoundaryEdges edges = build_boundary_edges(mesh);
  std::vector<Vec3> normals(nf);
  for (std::size_t f = 0; f < nf; ++f) normals[f] = mesh.boundary_face_normal(BoundaryFaceId(static_cast<std::uint32_t>(f)));
  const double cos_limit = std::cos(options.feature_angle_deg * std::numbers::pi / 180.0);

  // Whether the fill may cross boundary edge e; decided once per edge.
  std::vector<std::uint8_t> open(edges.size(), 0);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto faces = edges.edge_faces(e);
    if (faces.size() != 2) continue;
    const double c = dot(normals[faces[0].index()], normals[faces[1].index()]);
    // angle < feature angle  <=>  cos(angle) > cos(feature angle)
    open[e] = c > cos_limit ? 1 : 0;
  }

  std::vector<int> labels(nf, 0);
  int next_label = 0;
  std::vector<std::uint32_t> stack;
  for (std::size_t seed = 0; seed < nf; ++seed) {
    if (labels[seed] != 0) continue;
    const int label = ++next_label;
    labels[seed] = label;
    stack.assign(1, static_cast<std::uint32_t>(seed));
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      for (std::uint32_t e : edges.face_edges[f]) {
        if (!open[e]) continue;
        for (BoundaryFaceId g : edges.edge_faces(e)) {
          if (labels[g.index()] != 0) continue;
          labels[g.index()] = label;
          stack.push_back(g.value);
        }
      }
    }
  }
  return labels;
}

}  // namespace dualblock
