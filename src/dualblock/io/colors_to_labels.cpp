#include "dualblock/io/colors_to_labels.h"

#include <algorithm>
#include <map>
#include <string>

#include "dualblock/geometry/boundary_edges.h"

namespace dualblock {
namespace {

int color_at(const std::vector<int>& colors, VertexId v) { return colors.empty() ? 0 : colors[v.index()]; }

std::string face_name(const TetMesh& mesh, std::size_t f) {
  const auto v = mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)));
  return "boundary face " + std::to_string(f) + " (vertices " + std::to_string(v[0].value) + ", " +
         std::to_string(v[1].value) + ", " + std::to_string(v[2].value) + ")";
}

// Whether the edge a-b lies on a curve according to the colours.
bool is_curve_edge(const VertexColors& colors, VertexId a, VertexId b) {
  const int ca = color_at(colors.curve, a), cb = color_at(colors.curve, b);
  const bool va = color_at(colors.vertex, a) > 0, vb = color_at(colors.vertex, b) > 0;
  if (ca > 0 && ca == cb) return true;
  if ((ca > 0 && vb) || (cb > 0 && va)) return true;
  return va && vb;
}

}  // namespace

Expected<std::vector<int>> face_labels_from_colors(const TetMesh& mesh, const VertexColors& colors) {
  const std::size_t nv = mesh.num_vertices();
  if (colors.surface.size() != nv) {
    return input_error("BND_SURFACE_COLOR: " + std::to_string(colors.surface.size()) + " values for " +
                       std::to_string(nv) + " points");
  }
  if (!colors.curve.empty() && colors.curve.size() != nv) {
    return input_error("BND_CURVE_COLOR: " + std::to_string(colors.curve.size()) + " values for " +
                       std::to_string(nv) + " points");
  }
  if (!colors.vertex.empty() && colors.vertex.size() != nv) {
    return input_error("BND_VERTEX_COLOR: " + std::to_string(colors.vertex.size()) + " values for " +
                       std::to_string(nv) + " points");
  }

  const std::size_t nf = mesh.num_boundary_faces();
  std::vector<int> labels(nf, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    for (VertexId v : mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)))) {
      const int s = colors.surface[v.index()];
      if (s <= 0) continue;
      if (labels[f] != 0 && labels[f] != s) {
        return input_error(face_name(mesh, f) + " has vertices of different surface colours " +
                           std::to_string(std::min(labels[f], s)) + " and " + std::to_string(std::max(labels[f], s)));
      }
      labels[f] = s;
    }
  }

  const BoundaryEdges edges = build_boundary_edges(mesh);
  std::vector<std::uint8_t> open(edges.size(), 0);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    open[e] = edges.edge_faces(e).size() == 2 && !is_curve_edge(colors, edges.edges[e][0], edges.edges[e][1]);
  }
  // Rounds of a breadth-first fill: a face only sees labels of earlier rounds, so the result does
  // not depend on the face order. Each round visits the neighbours of the previous round's faces.
  const auto best_neighbour_label = [&](std::size_t f) {
    int best = 0;
    for (std::uint32_t e : edges.face_edges[f]) {
      if (!open[e]) continue;
      for (BoundaryFaceId g : edges.edge_faces(e)) {
        const int l = labels[g.index()];
        if (l > 0 && (best == 0 || l < best)) best = l;
      }
    }
    return best;
  };
  std::vector<std::uint32_t> frontier;
  for (std::size_t f = 0; f < nf; ++f) {
    if (labels[f] != 0) frontier.push_back(static_cast<std::uint32_t>(f));
  }
  for (std::size_t round = 0; round < nf && !frontier.empty(); ++round) {
    std::vector<std::uint32_t> candidates;
    for (std::uint32_t f : frontier) {
      for (std::uint32_t e : edges.face_edges[f]) {
        if (!open[e]) continue;
        for (BoundaryFaceId g : edges.edge_faces(e)) {
          if (labels[g.index()] == 0) candidates.push_back(g.value);
        }
      }
    }
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    std::vector<int> new_labels(candidates.size());
    for (std::size_t i = 0; i < candidates.size(); ++i) new_labels[i] = best_neighbour_label(candidates[i]);
    for (std::size_t i = 0; i < candidates.size(); ++i) labels[candidates[i]] = new_labels[i];
    frontier = std::move(candidates);
  }

  std::size_t missing = 0, first = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    if (labels[f] != 0) continue;
    if (missing++ == 0) first = f;
  }
  if (missing > 0) {
    return input_error(face_name(mesh, first) + " gets no surface colour from its vertices or neighbours (" +
                       std::to_string(missing) + " such boundary faces)");
  }
  return labels;
}

Expected<GeometryModel> build_topology_from_colors(const TetMesh& mesh, const VertexColors& colors,
                                                   const FeatureTaggingOptions& tagging) {
  auto labels = face_labels_from_colors(mesh, colors);
  if (!labels) return labels.error();
  auto model = build_topology_from_face_labels(mesh, *labels, TopologyOptions{"colors", tagging});
  if (!model) return model;
  GeometryModel& geometry = *model;

  std::vector<std::map<int, std::size_t>> curve_colours(geometry.curves.size());
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v) {
    const Classification cls = geometry.vertex_classification[v];
    const VertexId id(static_cast<std::uint32_t>(v));
    if (cls.dim == 0) {
      const int c = color_at(colors.vertex, id);
      geometry.vertices[cls.id].source_tag = c > 0 ? c : -1;
    } else if (cls.dim == 1) {
      const int c = color_at(colors.curve, id);
      if (c > 0) ++curve_colours[cls.id][c];
    }
  }
  for (std::size_t c = 0; c < geometry.curves.size(); ++c) {
    int best = -1;
    std::size_t best_count = 0;
    for (const auto& [colour, count] : curve_colours[c]) {  // ascending colour: ties keep the smallest
      if (count > best_count) {
        best = colour;
        best_count = count;
      }
    }
    geometry.curves[c].source_tag = best;
  }
  return model;
}

Status check_colors_consistency(const TetMesh& mesh, const VertexColors& colors, const GeometryModel& geometry) {
  const std::size_t nv = mesh.num_vertices();
  if (colors.vertex.size() != nv) {
    return input_error("BND_VERTEX_COLOR: " + std::to_string(colors.vertex.size()) + " values for " +
                       std::to_string(nv) + " points");
  }
  if (geometry.vertex_classification.size() != nv) {
    return input_error("geometry classifies " + std::to_string(geometry.vertex_classification.size()) +
                       " vertices, the mesh has " + std::to_string(nv));
  }
  std::size_t mismatches = 0, first = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    if (colors.vertex[v] <= 0 || geometry.vertex_classification[v].dim == 0) continue;
    if (mismatches++ == 0) first = v;
  }
  if (mismatches == 0) return Ok{};
  const Classification cls = geometry.vertex_classification[first];
  static const char* const kDimNames[] = {"vertex", "curve", "surface", "volume"};
  const char* dim_name = cls.dim < 4 ? kDimNames[cls.dim] : "entity";
  return input_error("vertex " + std::to_string(first) + " has vertex colour " + std::to_string(colors.vertex[first]) +
                     " but the derived topology puts it on " + dim_name + " " + std::to_string(cls.id) + " (" +
                     std::to_string(mismatches) + " coloured vertices are not geometric vertices)");
}

}  // namespace dualblock
