#pragma once
// The sheets an expert starts from, read off the part's features (no sheet needed):
// - mid-sheets between parallel planar faces: along each direction of planar faces, the levels of
//   those faces and of the part's extent, and a sheet halfway between each two consecutive levels
//   (a concave curve's faces are levels too, so the sheets either side of its mirror plane come out
//   here, and say so);
// - the O-grid boundary sheet of each curved surface group (surfaces joined by smooth curves, one of
//   them not planar): a hole, a boss or a round.
#include <vector>

#include "dualblock/assist/suggestion.h"

namespace dualblock {

struct FeatureSheetOptions {
  double parallel_deg = 3;       // planar faces within this of one direction share it
  double planar_deg = 2;         // a surface is planar when all its faces' normals are within this of their mean
  double min_gap_edges = 2;      // consecutive levels closer than this (edge lengths) are one level
};

// A sharp curve is concave when the part's inside spans more than 180 degrees around it: the face
// on one side rises above the other's plane. Read on the curve's segments' boundary faces (a vote).
// Cost: O(#segments of the curve x degree).
bool curve_is_concave(const TetMesh& mesh, const GeometryModel& geometry, CurveId curve);

// Suggestions in a fixed order (mid-sheets by direction then level, then boundary sheets by group),
// source "feature", each with its reason and priority; untried. Cost: O(#T) per mid-sheet level
// (the pick is the most interior tet on the level), O(#BF) for the groups.
std::vector<SheetSuggestion> feature_sheets(const SheetTracer& in, double edge_length, const FeatureSheetOptions& options = {});

}  // namespace dualblock
