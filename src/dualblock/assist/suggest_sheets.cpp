#include "dualblock/assist/suggest_sheets.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "dualblock/assist/violation_sheets.h"

namespace dualblock {

namespace {

Vec3 vec3_of(const nlohmann::json& v) { return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}; }

bool already_there(const SheetTracer& in, const std::vector<AssistSheet>& sheets, const nlohmann::json& command, double h) {
  const std::string cmd = command.value("cmd", "");
  if (cmd == "boundary_sheet") {
    const SurfaceId surface = in.projector.project_on_boundary(vec3_of(command["at"])).surface;
    for (const AssistSheet& s : sheets)
      if (s.command.value("cmd", "") == "boundary_sheet" && !s.command.contains("surfaces") &&
          in.projector.project_on_boundary(vec3_of(s.command["at"])).surface == surface)
        return true;
    return false;
  }
  if (cmd != "sheet") return false;
  const Vec3 at = vec3_of(command["at"]), dir = normalized(vec3_of(command["dir"]));
  const double cos_limit = std::cos(25.0 * 3.14159265358979323846 / 180);
  for (const AssistSheet& s : sheets)
    for (const EdgeCut& c : s.sheet->cuts)
      if (norm(c.point - at) < h && std::abs(dot(c.normal, dir)) > cos_limit) return true;
  return false;
}

// Blocks with a flat or inverted corner next to a concave curve: the curve's mirror sheets first.
void boost_mirrors(const TetMesh& mesh, const GeometryModel& geometry, const BlockStructure& blocks, double h,
                   std::vector<SheetSuggestion>& list) {
  for (std::uint32_t b = 0; b < blocks.blocks.size(); ++b) {
    const Block& block = blocks.blocks[b];
    if (block.min_corner_jacobian > 0.1) continue;
    Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (auto n : block.nodes)
      for (int k = 0; k < 3; ++k)
        lo[k] = std::min(lo[k], blocks.nodes[n].position[k] - h), hi[k] = std::max(hi[k], blocks.nodes[n].position[k] + h);
    for (SheetSuggestion& s : list)
      for (auto c : s.curves) {
        bool near = false;
        for (const auto& seg : geometry.curves[c].segments) {
          const Vec3 p = mesh.point(seg[0]);
          near = near || (p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1] && p[2] >= lo[2] && p[2] <= hi[2]);
        }
        if (!near || s.source == "blocks") continue;
        s.source = "blocks";
        s.priority += 5;
        s.reason = fmt::format("block {} has a flat or inverted corner (scaled Jacobian {:.2g}) next to concave curve {}: {}", b,
                               block.min_corner_jacobian, c, s.reason);
      }
  }
}

// Sheets through the middle of the worst blocks (a flat or inverted corner), along the frame there: the
// block is split where it folds (across an arch's opening, a prism's sharp corner).
void block_sheets(const SheetTracer& in, const BlockStructure& blocks, std::vector<SheetSuggestion>& list) {
  std::vector<std::uint32_t> bad;
  for (std::uint32_t b = 0; b < blocks.blocks.size(); ++b)
    if (blocks.blocks[b].min_corner_jacobian <= 0.1) bad.push_back(b);
  std::stable_sort(bad.begin(), bad.end(), [&](auto a, auto b) {
    return blocks.blocks[a].min_corner_jacobian < blocks.blocks[b].min_corner_jacobian;
  });
  const auto bb = in.mesh.bounding_box();
  const double scale = std::hypot(bb[3] - bb[0], bb[4] - bb[1], bb[5] - bb[2]);
  for (std::size_t k = 0; k < bad.size() && k < 4; ++k) {
    const Block& block = blocks.blocks[bad[k]];
    Vec3 c{0, 0, 0};
    for (auto n : block.nodes) c = c + 0.125 * blocks.nodes[n].position;
    const TetId t = in.locator.locate(c);
    const auto at = inside_point(in.locator, c, in.mesh.tet_centroid(t));
    if (!at) continue;
    for (const Vec3& axis : frame_axes_at(in, *at)) {
      SheetSuggestion s;
      s.command = {{"cmd", "sheet"}, {"at", point_json(*at, scale)}, {"dir", direction_json(axis)}};
      s.source = "blocks";
      s.reason = fmt::format("block {} has a flat or inverted corner (scaled Jacobian {:.2g}): a sheet through its middle "
                             "along frame axis {}",
                             bad[k], block.min_corner_jacobian, direction_words(axis));
      s.priority = 4;
      list.push_back(std::move(s));
    }
  }
}

std::vector<SheetSuggestion> gather(const SheetTracer& in, double h, const std::vector<AssistSheet>& sheets,
                                    const BlockStructure* blocks, const SheetSetScore& now, const SuggestOptions& options,
                                    TraceCache& cache) {
  if (!cache.have_features) cache.features = feature_sheets(in, h, options.features), cache.have_features = true;
  std::vector<SheetSuggestion> all;
  // With no sheet yet, the sheets an expert starts from come first.
  for (const SheetSuggestion& s : cache.features)
    if (!already_there(in, sheets, s.command, h)) {
      all.push_back(s);
      if (sheets.empty()) all.back().priority += 5;
    }
  for (SheetSuggestion& s : violation_sheets(in, h, sheets, *now.dual, *now.validity))
    if (s.command["cmd"] == "remove_sheet" || s.replaces || !already_there(in, sheets, s.command, h)) all.push_back(std::move(s));
  if (blocks) {
    boost_mirrors(in.mesh, in.geometry, *blocks, h, all);
    block_sheets(in, *blocks, all);
  }
  // One entry per command: the first reason, the highest priority.
  std::vector<SheetSuggestion> merged;
  for (SheetSuggestion& s : all) {
    auto it = std::find_if(merged.begin(), merged.end(), [&](const SheetSuggestion& m) { return m.command == s.command; });
    if (it == merged.end()) merged.push_back(std::move(s));
    else it->priority = std::max(it->priority, s.priority);
  }
  std::stable_sort(merged.begin(), merged.end(), [](const auto& a, const auto& b) { return a.priority > b.priority; });
  return merged;
}

std::uint32_t next_id_of(const std::vector<AssistSheet>& sheets) {
  std::uint32_t id = 0;
  for (const AssistSheet& s : sheets) id = std::max(id, s.id);
  return id + 1;
}


std::optional<SheetSuggestion> plane_variant(const SheetTracer& in, const SheetSuggestion& s, const SuggestOptions& options,
                                             TraceCache& cache) {
  if (s.trial.status != "closed" && s.trial.status != "stopped") return std::nullopt;
  if (s.command["cmd"] != "sheet" || s.source != "feature") return std::nullopt;
  const auto traced = cached_trace(in, s.command, cache);
  if (!traced || !(traced->start_angle_deg > options.plane_beyond_deg)) return std::nullopt;
  SheetSuggestion plane = s;
  plane.command = {{"cmd", "plane_sheet"}, {"at", s.command["at"]}, {"normal", s.command["dir"]}};
  plane.trial = {};
  plane.reason += fmt::format(" (as a plane: the field's axis there is {:.0f} deg from it)", traced->start_angle_deg);
  return plane;
}

// Traces the suggestion (through the cache) and scores the sheets with it.
void try_suggestion(const SheetTracer& in, const std::vector<AssistSheet>& sheets, std::uint32_t next_id,
                    const SuggestOptions& options, TraceCache& cache, SheetSuggestion& s) {
  SuggestionTrial& t = s.trial;
  t.tried = true;
  std::shared_ptr<const DualSheet> traced;
  if (s.command["cmd"] != "remove_sheet") {
    traced = cached_trace(in, s.command, cache, &t.message);
    if (!traced) {
      t.status = "error";
      return;
    }
    t.status = traced->status == SheetStatus::closed ? "closed" : "stopped";
    t.tets = traced->tets().size();
    if (!traced->stops.empty()) t.message = traced->stops.front().message;
  } else {
    t.status = "removed";
  }
  const SheetSetScore after =
      score_sheet_set(in.mesh, in.geometry, in.singularities, sheets_after(sheets, s, traced.get(), next_id), options.validity);
  t.violations = after.violations;
  t.valid = after.valid;
  t.score = after.score;
}

}  // namespace

std::shared_ptr<const DualSheet> cached_trace(const SheetTracer& in, const nlohmann::json& command, TraceCache& cache,
                                              std::string* error) {
  const std::string key = command.dump();
  if (auto it = cache.sheets.find(key); it != cache.sheets.end()) return it->second;
  if (auto it = cache.errors.find(key); it != cache.errors.end()) {
    if (error) *error = it->second;
    return nullptr;
  }
  auto sheet = trace_sheet_command(command, in);
  if (!sheet) {
    cache.errors[key] = sheet.error().message;
    if (error) *error = sheet.error().message;
    return nullptr;
  }
  auto shared = std::make_shared<const DualSheet>(std::move(*sheet));
  cache.sheets[key] = shared;
  return shared;
}

std::vector<SheetRef> sheets_after(const std::vector<AssistSheet>& sheets, const SheetSuggestion& s, const DualSheet* traced,
                                   std::uint32_t next_id) {
  const bool removal = s.command.value("cmd", "") == "remove_sheet";
  const std::uint32_t gone = removal ? s.command["id"].get<std::uint32_t>() : s.replaces;
  std::vector<SheetRef> refs;
  for (const AssistSheet& a : sheets)
    if (a.id != gone) refs.push_back({a.id, a.sheet.get()});
  if (!removal && traced) refs.push_back({next_id, traced});
  return refs;
}

SuggestResult suggest_sheets(const SheetTracer& in, const std::vector<AssistSheet>& sheets, const BlockStructure* blocks,
                             const SuggestOptions& options, TraceCache* cache_in) {
  const auto start = std::chrono::steady_clock::now();
  TraceCache local;
  TraceCache& cache = cache_in ? *cache_in : local;
  const double h = mean_edge_length(in.mesh);
  std::vector<SheetRef> refs;
  for (const AssistSheet& s : sheets) refs.push_back({s.id, s.sheet.get()});
  const SheetSetScore now = score_sheet_set(in.mesh, in.geometry, in.singularities, refs, options.validity);
  SuggestResult result;
  result.violations = now.violations;
  result.valid = now.valid;
  result.score = now.score;
  result.suggestions = gather(in, h, sheets, blocks, now, options, cache);
  const std::uint32_t next_id = next_id_of(sheets);
  for (std::size_t i = 0; i < result.suggestions.size(); ++i) {
    if (!options.try_them || result.tried >= options.max_tries) break;
    try_suggestion(in, sheets, next_id, options, cache, result.suggestions[i]);
    ++result.tried;
    // A field sheet whose frame axis is far from the direction asked for: the plane the user meant.
    if (auto plane = plane_variant(in, result.suggestions[i], options, cache))
      if (std::none_of(result.suggestions.begin(), result.suggestions.end(),
                       [&](const SheetSuggestion& o) { return o.command == plane->command; }))
        result.suggestions.push_back(std::move(*plane));
    // A field sheet that stops usually closes a few edges to one side: the same pick with snap.
    const SheetSuggestion& s = result.suggestions[i];
    if (s.trial.status == "stopped" && s.command["cmd"] == "sheet" && !s.command.contains("snap")) {
      SheetSuggestion snap = s;
      snap.command["snap"] = std::round(options.snap_edges * h * 1e4) / 1e4;
      snap.trial = {};
      snap.priority -= 0.5;
      snap.reason += fmt::format(" (snapped: the pick stops at {})", s.trial.message);
      if (std::none_of(result.suggestions.begin(), result.suggestions.end(),
                       [&](const SheetSuggestion& o) { return o.command == snap.command; }))
        result.suggestions.push_back(std::move(snap));
    }
  }
  auto rank = [](const SheetSuggestion& s) {
    if (!s.trial.tried) return 1;
    return s.trial.status == "error" ? 2 : 0;
  };
  std::stable_sort(result.suggestions.begin(), result.suggestions.end(), [&](const auto& a, const auto& b) {
    if (rank(a) != rank(b)) return rank(a) < rank(b);
    if (rank(a) == 0 && a.trial.score != b.trial.score) return a.trial.score < b.trial.score;
    return a.priority > b.priority;
  });
  if (result.suggestions.size() > options.max_suggestions) result.suggestions.resize(options.max_suggestions);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace dualblock
