#pragma once
// GMDS boundary colours (per-point BND_VERTEX/CURVE/SURFACE_COLOR) to surface labels per
// boundary face, and the check that the topology derived from them matches the colours.
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "dualblock/io/raw_mesh.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

// Returns #boundary faces labels (the GMDS surface colours, > 0).
// A face takes the surface colour of its vertices with a surface colour > 0; they must agree.
// Faces whose vertices all lie on curves or geometric vertices (no surface colour) take the label
// of an edge-adjacent labelled face, repeated until stable (breadth-first rounds, at most #BF; in each
// round a face takes the smallest label among its neighbours labelled in earlier rounds). Propagation never
// crosses an edge that lies on a curve: both endpoints on the same curve colour, a curve-coloured
// and a vertex-coloured endpoint, or two vertex-coloured endpoints; nor a non-manifold edge.
// colors.surface must have #V entries; colors.curve and colors.vertex #V entries or none.
// Errors (naming the face or array): wrong array sizes, a face whose vertices carry different
// surface colours, boundary faces left without a label (the first one and how many).
// Cost: O(#BF log #BF).
Expected<std::vector<int>> face_labels_from_colors(const TetMesh& mesh, const VertexColors& colors);

// face_labels_from_colors, then build_topology_from_face_labels with source "colors". Vertex
// source_tag: the vertex colour of its mesh vertex (-1 when 0); curve source_tag: the most common
// curve colour of its interior vertices (ties: the smallest; -1 when none).
Expected<GeometryModel> build_topology_from_colors(const TetMesh& mesh, const VertexColors& colors,
                                                   const FeatureTaggingOptions& tagging = {});

// Every vertex with a vertex colour > 0 must be classified on a geometric vertex (dim 0) of
// `geometry` (built on `mesh`). The error names the first mismatching vertex and the count.
// Cost: O(#V).
Status check_colors_consistency(const TetMesh& mesh, const VertexColors& colors, const GeometryModel& geometry);

}  // namespace dualblock
