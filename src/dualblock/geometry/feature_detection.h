#pragma once
// Surface patches of a mesh without geometry: the boundary split along its sharp edges.
#include <vector>

#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct FeatureDetectionOptions {
  // Two boundary faces sharing an edge belong to the same surface when the angle between their
  // outward normals is below this (degrees).
  double feature_angle_deg = 30.0;
};

// Returns #boundary faces labels in 1..k: flood fill over boundary edges with exactly two boundary
// faces whose normals differ by less than feature_angle_deg (non-manifold edges always block).
// Regions are numbered in order of their smallest face id. Feed the result to
// build_topology_from_face_labels. Note that a smooth region closing on itself (a cylinder side)
// stays one label, and a gently curved region is never split however much it turns overall.
// Cost: O(#BF log #BF).
std::vector<int> detect_surface_labels(const TetMesh& mesh, const FeatureDetectionOptions& options = {});

}  // namespace dualblock
