#pragma once
// Builds a discrete B-rep (GeometryModel) from a label per boundary face of a TetMesh:
// detected features, MEDIT triangle references or GMDS surface colours.
#include <string>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/geometry/feature_tagging.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct TopologyOptions {
  // Copied to GeometryModel::source: "features", "references", "colors".
  std::string source = "features";
  // Passed to tag_features once the topology is built.
  FeatureTaggingOptions tagging{};
};

// face_labels: #boundary faces, the source's surface tag of each face (any int).
//
// Surfaces: one per distinct label, ascending label order, source_tag = label, faces ascending.
// Curves: the boundary edges whose boundary faces carry different labels, and the non-manifold
// boundary edges (!= 2 boundary faces), chained into curves. A chain is split at the vertices where
// the number of curve edges is not 2 or where the set of surfaces along the curve changes; those
// vertices are the geometric vertices (position = mesh point, ascending mesh vertex id). A boundary
// vertex on no curve edge whose faces carry several labels (two surfaces touching at a point) is an
// isolated geometric vertex. A closed chain without such a vertex is a curve with 0 vertices; a
// chain closing on one vertex has that vertex once. Curves are numbered by their smallest segment
// (lexicographic on sorted vertex pairs); segments are listed in walking order from vertices[0]
// (the smaller id), each as (from, to). Curve surfaces ascending. Volumes: one per edge-connected
// component of tets, numbered by smallest tet id.
// Vertices, curves and volumes have no source tag (-1).
// Classification: dim 0 geometric vertex, 1 vertex interior to a curve, 2 other boundary vertex
// (surface of its incident boundary face of smallest id), 3 interior vertex (its tets' volume;
// volume 0 for a vertex used by no tet).
// Then tag_features(mesh, model, options.tagging) sets curve kinds and corners.
//
// Errors: face_labels.size() != #boundary faces.
// Cost: O(#BF log #BF + #T + #V).
Expected<GeometryModel> build_topology_from_face_labels(const TetMesh& mesh, const std::vector<int>& face_labels,
                                                        const TopologyOptions& options = {});

}  // namespace dualblock
