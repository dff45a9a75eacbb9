#pragma once
// The stable JSON report of a loaded model (keys documented in docs/journal.md).
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "dualblock/io/model.h"

namespace dualblock {

struct ClassificationCounts {
  std::size_t on_vertex = 0, on_curve = 0, on_surface = 0, interior = 0;
};
ClassificationCounts count_classification(const GeometryModel& geometry);

// Keys: model, mesh, geometry, classification, bbox, volume, frames_present, timings_s, gmsh, warnings.
nlohmann::json model_report(const Model& model);

// entities.{vertices: [{id, at, corner, tag}], curves: [{id, kind, vertices, surfaces, length, tag}],
// surfaces: [{id, faces, area, bbox, curves, tag}]}: where every geometric entity is, by the ids the
// validity messages use.
nlohmann::json geometry_entities_report(const Model& model);
// Plain text of the same, one entity a line.
std::string format_geometry_entities(const nlohmann::json& entities);

struct FrameStage;
// Keys: frame.{source,energy_per_edge,alignment_deg_max,alignment_deg_mean,iterations,...},
// singularity.{singular_tets,lines,points_interior,points_boundary,lines_3_5,line_list[]}.
nlohmann::json frame_report(const FrameStage& stage);

struct SessionSheet;
struct ScanStage;
struct CheckStage;
struct BlockStructure;
struct HexStage;
// sheets[]: {id, kind, tets, status, stops: [{reason, at, message}], self_intersections, time_ms, offset,
// start: {at, normal, axis, dir, angle_deg, next_angle_deg}, warnings, bbox}.
nlohmann::json sheets_report(const std::vector<SessionSheet>& sheets);
nlohmann::json scans_report(const std::vector<std::shared_ptr<const ScanStage>>& scans);
// validity.{valid, dual_zones, dual_nodes, violations: [{rule, message, zones, entities, at}]}.
nlohmann::json validity_report(const CheckStage& check);
// blocks.{count, nodes, faces, boundary_faces, edges, min_corner_jacobian, conforming, problems}.
nlohmann::json blocks_report(const BlockStructure& blocks);
// hex.{cells,nodes,blocks,boundary_quads,min_scaled_jacobian,mean_scaled_jacobian,inverted,degenerate,
// histogram{bins,lo,hi,counts},max_boundary_distance}
nlohmann::json hex_report(const HexStage& hex);

struct SuggestStage;
struct AutoStage;
// suggestions.{sheets, violations, valid, score, tried, seconds, list: [{rank, command, source, rule, reason,
// priority, replaces, trial: {status, message, tets, violations, valid, score}}]}.
nlohmann::json suggestions_report(const SuggestStage& stage);
// auto.{status, tried, accepted, backtracks, rounds, seconds, time_limit, timed_out, sheets, commands, moves}.
nlohmann::json auto_report(const AutoStage& stage);

// A short human-readable rendering of model_report's keys.
std::string format_model_report(const nlohmann::json& report);

}  // namespace dualblock
