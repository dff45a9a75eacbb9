#include "dualblock/hex/generate_hex_mesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "dualblock/hex/block_angles.h"
#include "dualblock/hex/edge_counts.h"
#include "dualblock/hex/hex_quality.h"
#include "dualblock/hex/refine_hex_mesh.h"
#include "dualblock/hex/smooth_hex_mesh.h"

namespace dualblock {

namespace {

using Int3 = std::array<std::int64_t, 3>;

// Block-local faces as the grid sees them: axis, side (0: index 0, 1: index n), VTK corners.
struct LocalFace {
  int axis;
  int side;
  std::array<int, 4> corners;
  std::array<int, 4> hex_face;  // the outward quad of a cell on this face, as local hex corners
};
constexpr std::array<LocalFace, 6> kLocalFaces = {{{0, 0, {0, 3, 7, 4}, {3, 0, 4, 7}},
                                                   {0, 1, {1, 2, 6, 5}, {1, 2, 6, 5}},
                                                   {1, 0, {0, 1, 5, 4}, {0, 1, 5, 4}},
                                                   {1, 1, {3, 2, 6, 7}, {2, 3, 7, 6}},
                                                   {2, 0, {0, 1, 2, 3}, {0, 3, 2, 1}},
                                                   {2, 1, {4, 5, 6, 7}, {4, 5, 6, 7}}}};

// Grid position (in cells) of VTK corner c of a block with the given cells.
Int3 corner_position(int c, const std::array<std::uint32_t, 3>& n) {
  static constexpr std::array<std::array<int, 3>, 8> bits = {
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
  return {bits[c][0] * std::int64_t(n[0]), bits[c][1] * std::int64_t(n[1]), bits[c][2] * std::int64_t(n[2])};
}

std::string point_text(const Vec3& p) { return fmt::format("({:.4g}, {:.4g}, {:.4g})", p[0], p[1], p[2]); }

const char* dim_name(int dim) {
  static const char* names[] = {"vertex", "curve", "surface", "volume"};
  return names[std::clamp(dim, 0, 3)];
}

// Projection on the entity an edge or face is classified on; interior: identity.
bool project_on(const BoundaryProjector& projector, const Classification& on, Vec3& p) {
  if (on.dim == 1) {
    const ProjectionResult r = projector.project_on_curve(CurveId(on.id), p);
    if (!std::isfinite(r.distance)) return false;
    p = r.point;
  } else if (on.dim == 2) {
    const ProjectionResult r = projector.project_on_surface(SurfaceId(on.id), p);
    if (!std::isfinite(r.distance)) return false;
    p = r.point;
  }
  return true;
}

// As above; on several entities of dimension on.dim (`ids`: surfaces joined by smooth curves, curves
// continuing each other, see BlockFace::surfaces and BlockEdge::entities): on the nearest of them,
// which `chosen` then names.
bool project_on(const BoundaryProjector& projector, const Classification& on, const std::vector<std::uint32_t>& ids,
                Vec3& p, Classification* chosen = nullptr) {
  if ((on.dim != 1 && on.dim != 2) || ids.size() < 2) {
    if (chosen) *chosen = on;
    return project_on(projector, on, p);
  }
  if (on.dim == 2) {
    // The surface of the nearest boundary face, when it is one of them: a CAD surface extends beyond
    // its trimmed face (a round top's cylinder under the flat faces it continues), so the nearest
    // untrimmed surface can be the wrong one.
    const BoundaryProjectionResult r = projector.project_on_boundary(p);
    if (std::isfinite(r.distance) && std::find(ids.begin(), ids.end(), r.surface.value) != ids.end()) {
      p = r.point;
      if (chosen) *chosen = Classification{2, r.surface.value};
      return true;
    }
  }
  double best = std::numeric_limits<double>::infinity();
  Vec3 point = p;
  for (std::uint32_t id : ids) {
    const ProjectionResult r =
        on.dim == 1 ? projector.project_on_curve(CurveId(id), p) : projector.project_on_surface(SurfaceId(id), p);
    if (std::isfinite(r.distance) && r.distance < best) {
      best = r.distance;
      point = r.point;
      if (chosen) *chosen = Classification{on.dim, id};
    }
  }
  if (!std::isfinite(best)) return false;
  p = point;
  return true;
}

// The edge from a to b on its entity: `segments` (a power of two) pieces by midpoint subdivision,
// each new midpoint projected, so the polyline follows curved entities without folding.
bool edge_polyline(const BoundaryProjector& projector, const Classification& on, const std::vector<std::uint32_t>& ids,
                   const Vec3& a, const Vec3& b, std::uint32_t segments, std::vector<Vec3>& out) {
  out.assign({a, b});
  if (on.dim == 3) return true;
  std::vector<Vec3> next;
  while (out.size() - 1 < segments) {
    next.clear();
    next.reserve(2 * out.size());
    for (std::size_t i = 0; i + 1 < out.size(); ++i) {
      Vec3 mid = 0.5 * (out[i] + out[i + 1]);
      if (!project_on(projector, on, ids, mid)) return false;
      next.push_back(out[i]);
      next.push_back(mid);
    }
    next.push_back(out.back());
    out.swap(next);
  }
  return true;
}

double polyline_length(const std::vector<Vec3>& line) {
  double s = 0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) s += norm(line[i + 1] - line[i]);
  return s;
}

// n + 1 points equally spaced in arc length along the polyline (both ends included).
std::vector<Vec3> arc_length_samples(const std::vector<Vec3>& line, std::uint32_t n) {
  std::vector<double> cumulative(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i) cumulative[i] = cumulative[i - 1] + norm(line[i] - line[i - 1]);
  const double total = cumulative.back();
  std::vector<Vec3> out(n + 1);
  out.front() = line.front();
  out.back() = line.back();
  std::size_t seg = 0;
  for (std::uint32_t t = 1; t < n; ++t) {
    const double s = total * t / n;
    while (seg + 2 < line.size() && cumulative[seg + 1] < s) ++seg;
    const double len = cumulative[seg + 1] - cumulative[seg];
    const double f = len > 0 ? std::clamp((s - cumulative[seg]) / len, 0.0, 1.0) : 0.0;
    out[t] = line[seg] + f * (line[seg + 1] - line[seg]);
  }
  return out;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::uint32_t pow2_at_least(std::uint32_t n) {
  std::uint32_t p = 1;
  while (p < n && p < (1u << 20)) p <<= 1;
  return p;
}

// Fewer inverted hexes, or as many and a higher minimum scaled Jacobian.
template <class A, class B>
bool better(const A& a, const B& b) {
  return a.inverted < b.inverted || (a.inverted == b.inverted && a.min_scaled_jacobian > b.min_scaled_jacobian);
}

// The multilevel start (HexMeshOptions::coarse_cells): the coarse level meshed and optimised (with
// `fix_flat`, the boundary nodes of the blocks with a flat angle stay), `out` interpolated in it; kept
// when no worse than the TFI (`tfi`: its quality). Returns the coarse hexes (0: no coarse level, or
// not kept: `out` is then unusable).
Expected<std::uint64_t> multilevel_start(const TetMesh& mesh, const GeometryModel& geometry, const BoundaryProjector& projector,
                                         const BlockStructure& blocks, const HexMeshOptions& options,
                                         const std::vector<std::uint32_t>& count, const std::vector<char>& flat, bool fix_flat,
                                         const HexQuality& tfi, HexMesh& out, HexMeshPasses* passes) {
  HexMeshOptions coarse_options;
  coarse_options.smooth = false;
  coarse_options.optimise = false;
  coarse_options.edge_counts = count;
  bool coarser = false;
  for (std::uint32_t& c : coarse_options.edge_counts) coarser = coarser || c > options.coarse_cells, c = std::min(c, options.coarse_cells);
  if (!coarser) return std::uint64_t(0);
  auto start = std::chrono::steady_clock::now();
  auto coarse = generate_hex_mesh(mesh, geometry, projector, blocks, coarse_options);
  if (!coarse) return coarse.error();
  HexOptimiseOptions coarse_optimisation = options.optimisation;
  coarse_optimisation.target_quality = options.coarse_target_quality;
  if (fix_flat) {
    coarse_optimisation.fixed.assign(coarse->points.size(), 0);
    for (std::size_t h = 0; h < coarse->hexes.size(); ++h)
      if (flat[coarse->hex_block[h]])
        for (std::uint32_t v : coarse->hexes[h]) coarse_optimisation.fixed[v] = coarse->point_on[v].dim < 3;
  }
  auto coarse_report = optimise_hex_mesh(*coarse, projector, coarse_optimisation);
  if (!coarse_report) return coarse_report.error();
  if (passes) passes->coarse_seconds += seconds_since(start), passes->coarse_optimisation = *coarse_report;
  start = std::chrono::steady_clock::now();
  if (auto ok = refine_from_coarse(*coarse, projector, out, options.refine); !ok) return ok.error();
  const HexQuality refined = measure_hex_quality(out, nullptr);
  if (passes) {
    passes->refine_seconds += seconds_since(start);
    passes->refined_inverted = refined.inverted;
    passes->refined_min_scaled_jacobian = refined.min_scaled_jacobian;
    passes->refined_mean_scaled_jacobian = refined.mean_scaled_jacobian;
  }
  return better(tfi, refined) ? std::uint64_t(0) : std::uint64_t(coarse->hexes.size());
}

// An optimised candidate of the target mesh.
struct Candidate {
  HexMesh mesh;
  HexOptimiseReport report;
  std::uint64_t coarse_hexes = 0;
  bool poor(double below) const { return report.inverted_after > 0 || report.min_scaled_jacobian_after < below; }
};

bool better_result(const HexOptimiseReport& a, const HexOptimiseReport& b) {
  return a.inverted_after < b.inverted_after ||
         (a.inverted_after == b.inverted_after && a.min_scaled_jacobian_after > b.min_scaled_jacobian_after);
}

// Optimisation of `out`, its report in `passes`. The starts, each optimised, the best result kept
// (fewest inverted, then the highest minimum): the multilevel start; with blocks with a flat angle
// and a result below coarse_retry_below, the multilevel start with their boundary fixed on the
// coarse level; with a result still inverted or below single_level_below, the TFI.
Status optimise_stage(const TetMesh& mesh, const GeometryModel& geometry, const BoundaryProjector& projector,
                      const BlockStructure& blocks, const HexMeshOptions& options, const std::vector<std::uint32_t>& count,
                      const Callbacks& callbacks, HexMesh& out, HexMeshPasses* passes) {
  callbacks.report_progress("hex: optimising", 0.8);
  const HexQuality tfi = measure_hex_quality(out, nullptr);
  std::vector<char> flat(blocks.blocks.size(), 0);
  bool any_flat = false;
  for (const auto& problem : find_flat_block_angles(blocks)) flat[problem.block] = 1, any_flat = true;
  const auto start = std::chrono::steady_clock::now();
  std::optional<Candidate> best;
  auto consider = [&](HexMesh& m, std::uint64_t coarse_hexes) -> Status {
    auto report = optimise_hex_mesh(m, projector, options.optimisation, callbacks);
    if (!report.ok()) return report.error();
    if (!best || better_result(*report, best->report)) best = Candidate{std::move(m), std::move(*report), coarse_hexes};
    return Ok{};
  };
  for (int fix = 0; options.coarse_cells > 0 && fix <= int(any_flat); ++fix) {
    if (fix && best && !best->poor(options.coarse_retry_below)) break;
    HexMesh m = out;
    auto started = multilevel_start(mesh, geometry, projector, blocks, options, count, flat, fix == 1, tfi, m, passes);
    if (!started) return started.error();
    if (*started > 0)
      if (auto ok = consider(m, *started); !ok) return ok;
  }
  if (!best || best->poor(options.single_level_below))
    if (auto ok = consider(out, 0); !ok) return ok;
  out = std::move(best->mesh);
  HexOptimiseReport& report = best->report;
  if (best->coarse_hexes > 0) report.passes.insert(report.passes.begin(), "multilevel");
  report.inverted_before = tfi.inverted;
  report.min_scaled_jacobian_before = tfi.min_scaled_jacobian;
  report.mean_scaled_jacobian_before = tfi.mean_scaled_jacobian;
  callbacks.message(LogLevel::info,
                    fmt::format("hex optimisation: {}{} region nodes, {} untangling iterations, {} quality sweeps; inverted {} -> {}, "
                                "min scaled Jacobian {:.4f} -> {:.4f}",
                                best->coarse_hexes ? fmt::format("from a coarse level of {} hexes, ", best->coarse_hexes) : std::string(),
                                report.region_nodes, report.untangle_iterations, report.quality_sweeps, report.inverted_before,
                                report.inverted_after, report.min_scaled_jacobian_before, report.min_scaled_jacobian_after));
  if (passes) {
    passes->optimised = true, passes->optimisation = report, passes->coarse_hexes = best->coarse_hexes;
    passes->optimise_seconds = seconds_since(start) - passes->coarse_seconds - passes->refine_seconds;
  }
  return Ok{};
}

}  // namespace

Expected<HexMesh> generate_hex_mesh(const TetMesh& mesh, const GeometryModel& geometry,
                                    const BoundaryProjector& projector, const BlockStructure& blocks,
                                    const HexMeshOptions& options, const Callbacks& callbacks, HexMeshPasses* passes) {
  // --- Options and input checks (user data: errors, never asserts).
  if (options.size && options.cells)
    return Error{ErrorKind::usage, "hex mesh: give a cell size or a cell count, not both"};
  if (options.cells && *options.cells == 0) return Error{ErrorKind::usage, "hex mesh: the cell count must be at least 1"};
  if (options.size && !(std::isfinite(*options.size) && *options.size > 0))
    return Error{ErrorKind::usage, fmt::format("hex mesh: the cell size must be positive and finite, not {}", *options.size)};
  if (options.smoothing_passes < 0)
    return Error{ErrorKind::usage, fmt::format("hex mesh: smoothing passes must be >= 0, not {}", options.smoothing_passes)};
  if (blocks.blocks.empty()) return input_error("hex mesh: the block structure has no blocks (run the blocks command first)");
  if (!blocks.conforming) {
    std::string problems;
    for (std::size_t i = 0; i < blocks.conformity_problems.size() && i < 3; ++i)
      problems += (i ? "; " : "") + blocks.conformity_problems[i];
    return input_error(fmt::format("hex mesh: the blocks are not conforming ({} problem(s): {})",
                                   blocks.conformity_problems.size(), problems.empty() ? "unknown" : problems));
  }
  auto entity_ok = [&](const Classification& c) {
    switch (c.dim) {
      case 0: return c.id < geometry.vertices.size();
      case 1: return c.id < geometry.curves.size();
      case 2: return c.id < geometry.surfaces.size();
      case 3: return true;
      default: return false;
    }
  };
  for (std::uint32_t b = 0; b < blocks.blocks.size(); ++b) {
    const auto& c = blocks.blocks[b].nodes;
    for (int i = 0; i < 8; ++i) {
      if (c[i] >= blocks.nodes.size())
        return internal_error(fmt::format("hex mesh: block {} refers to primal node {} of {}", b, c[i], blocks.nodes.size()));
      for (int j = 0; j < i; ++j)
        if (c[i] == c[j])
          return input_error(fmt::format("hex mesh: block {} is collapsed: its corners {} and {} are both primal node {} at {}",
                                         b, j, i, c[i], point_text(blocks.nodes[c[i]].position)));
    }
  }
  for (std::uint32_t n = 0; n < blocks.nodes.size(); ++n)
    if (!entity_ok(blocks.nodes[n].on))
      return internal_error(fmt::format("hex mesh: primal node {} is classified on a missing {} {}", n,
                                        dim_name(blocks.nodes[n].on.dim), blocks.nodes[n].on.id));
  for (std::uint32_t e = 0; e < blocks.edges.size(); ++e) {
    const BlockEdge& edge = blocks.edges[e];
    if (edge.nodes[0] >= blocks.nodes.size() || edge.nodes[1] >= blocks.nodes.size() || !entity_ok(edge.on) || edge.on.dim == 0)
      return internal_error(fmt::format("hex mesh: block edge {} ({}, {}) refers to a missing node or entity", e,
                                        edge.nodes[0], edge.nodes[1]));
  }
  for (std::uint32_t f = 0; f < blocks.faces.size(); ++f)
    if (!entity_ok(blocks.faces[f].on) || blocks.faces[f].on.dim < 2)
      return internal_error(fmt::format("hex mesh: block face {} is classified on a missing or wrong entity", f));

  if (passes)
    for (const auto& problem : find_flat_block_angles(blocks)) passes->block_angle_problems.push_back(problem.message);

  auto block_edges = block_edge_indices(blocks);
  if (!block_edges.ok()) return Error{block_edges.error().kind, "hex mesh: " + block_edges.error().message};

  // --- Edge curves on the geometry, and their lengths.
  callbacks.report_progress("hex: edges", 0.0);
  const std::size_t num_edges = blocks.edges.size();
  std::vector<std::vector<Vec3>> polylines(num_edges);
  std::vector<double> lengths(num_edges, 0.0);
  auto edge_text = [&](std::uint32_t e) {
    const BlockEdge& edge = blocks.edges[e];
    return fmt::format("block edge {} (primal nodes {} at {} and {} at {}, on {} {})", e, edge.nodes[0],
                       point_text(blocks.nodes[edge.nodes[0]].position), edge.nodes[1],
                       point_text(blocks.nodes[edge.nodes[1]].position), dim_name(edge.on.dim), edge.on.id);
  };
  auto build_polyline = [&](std::uint32_t e, std::uint32_t segments) {
    const BlockEdge& edge = blocks.edges[e];
    return edge_polyline(projector, edge.on, edge.entities, blocks.nodes[edge.nodes[0]].position,
                         blocks.nodes[edge.nodes[1]].position, segments, polylines[e]);
  };
  constexpr std::uint32_t kLengthSegments = 64;
  for (std::uint32_t e = 0; e < num_edges; ++e) {
    if (!build_polyline(e, kLengthSegments))
      return input_error(fmt::format("hex mesh: {}: the {} has nothing to project on", edge_text(e), dim_name(blocks.edges[e].on.dim)));
    lengths[e] = polyline_length(polylines[e]);
    if (!(lengths[e] > 0)) return input_error(fmt::format("hex mesh: {} has zero length", edge_text(e)));
  }

  // --- Counts per chord.
  EdgeCountOptions count_options;
  if (options.cells) {
    count_options.cells = options.cells;
  } else if (options.size) {
    count_options.size = options.size;
  } else {
    double sum = 0;
    for (double l : lengths) sum += l;
    count_options.size = sum / static_cast<double>(num_edges) / 4.0;
  }
  std::vector<std::uint32_t> count = options.edge_counts;
  if (count.empty()) {
    auto counts_or = compute_edge_counts(blocks, lengths, count_options);
    if (!counts_or.ok()) return Error{counts_or.error().kind, "hex mesh: " + counts_or.error().message};
    count = std::move(counts_or->count);
  } else if (count.size() != num_edges || std::find(count.begin(), count.end(), 0u) != count.end()) {
    return internal_error(fmt::format("hex mesh: {} edge counts for {} block edges, or a count of 0", count.size(), num_edges));
  }

  // --- Node budget (exact) before allocating anything large.
  std::vector<std::array<std::uint32_t, 3>> cells(blocks.blocks.size());
  std::uint64_t num_hexes = 0;
  for (std::size_t b = 0; b < blocks.blocks.size(); ++b) {
    for (int a = 0; a < 3; ++a) cells[b][a] = count[(*block_edges)[b][4 * a]];
    num_hexes += std::uint64_t(cells[b][0]) * cells[b][1] * cells[b][2];
  }
  // Faces: map sorted corners -> face index; per face its counts along (f0 f1) and (f0 f3).
  std::map<std::array<std::uint32_t, 4>, std::uint32_t> face_index;
  for (std::uint32_t f = 0; f < blocks.faces.size(); ++f) {
    auto key = blocks.faces[f].nodes;
    std::sort(key.begin(), key.end());
    face_index.emplace(key, f);
  }
  std::map<std::array<std::uint32_t, 2>, std::uint32_t> edge_index;
  for (std::uint32_t e = 0; e < num_edges; ++e)
    edge_index.emplace(std::array<std::uint32_t, 2>{std::min(blocks.edges[e].nodes[0], blocks.edges[e].nodes[1]),
                                                    std::max(blocks.edges[e].nodes[0], blocks.edges[e].nodes[1])},
                       e);
  auto find_edge = [&](std::uint32_t a, std::uint32_t b) -> std::uint32_t {
    auto it = edge_index.find({std::min(a, b), std::max(a, b)});
    return it == edge_index.end() ? UINT32_MAX : it->second;
  };
  std::vector<std::array<std::uint32_t, 4>> face_edges(blocks.faces.size());  // f0f1, f1f2, f3f2, f0f3
  std::vector<std::array<std::uint32_t, 2>> face_cells(blocks.faces.size());
  for (std::uint32_t f = 0; f < blocks.faces.size(); ++f) {
    const auto& n = blocks.faces[f].nodes;
    face_edges[f] = {find_edge(n[0], n[1]), find_edge(n[1], n[2]), find_edge(n[3], n[2]), find_edge(n[0], n[3])};
    for (std::uint32_t e : face_edges[f])
      if (e == UINT32_MAX)
        return internal_error(fmt::format("hex mesh: block face {} ({}, {}, {}, {}) has an edge missing from the block edges",
                                          f, n[0], n[1], n[2], n[3]));
    face_cells[f] = {count[face_edges[f][0]], count[face_edges[f][3]]};
    if (count[face_edges[f][2]] != face_cells[f][0] || count[face_edges[f][1]] != face_cells[f][1])
      return internal_error(fmt::format("hex mesh: block face {}: opposite edges have different counts", f));
  }

  std::vector<std::uint32_t> corner_id(blocks.nodes.size(), UINT32_MAX);
  std::uint64_t num_points = 0;
  for (const Block& block : blocks.blocks)
    for (std::uint32_t n : block.nodes)
      if (corner_id[n] == UINT32_MAX) corner_id[n] = 0;  // mark used; numbered below in index order
  for (std::uint32_t n = 0; n < blocks.nodes.size(); ++n)
    if (corner_id[n] != UINT32_MAX) corner_id[n] = static_cast<std::uint32_t>(num_points++);
  std::vector<std::uint64_t> edge_first(num_edges), face_first(blocks.faces.size()), block_first(blocks.blocks.size());
  for (std::size_t e = 0; e < num_edges; ++e) edge_first[e] = num_points, num_points += count[e] - 1;
  for (std::size_t f = 0; f < blocks.faces.size(); ++f)
    face_first[f] = num_points, num_points += std::uint64_t(face_cells[f][0] - 1) * (face_cells[f][1] - 1);
  for (std::size_t b = 0; b < blocks.blocks.size(); ++b)
    block_first[b] = num_points, num_points += std::uint64_t(cells[b][0] - 1) * (cells[b][1] - 1) * (cells[b][2] - 1);
  if (num_hexes > options.max_hexes || num_points >= UINT32_MAX)
    return input_error(fmt::format("hex mesh: {} hexes and {} nodes exceed the limit of {} hexes; use a larger size or fewer cells",
                                   num_hexes, num_points, options.max_hexes));

  HexMesh out;
  out.points.resize(num_points);
  out.point_on.resize(num_points);
  for (std::uint32_t n = 0; n < blocks.nodes.size(); ++n)
    if (corner_id[n] != UINT32_MAX) {
      out.points[corner_id[n]] = blocks.nodes[n].position;
      out.point_on[corner_id[n]] = blocks.nodes[n].on;
    }

  // --- Edge samples: global ids from edge.nodes[0] to edge.nodes[1].
  std::vector<std::vector<std::uint32_t>> edge_nodes(num_edges);
  for (std::uint32_t e = 0; e < num_edges; ++e) {
    const BlockEdge& edge = blocks.edges[e];
    const std::uint32_t n = count[e];
    // Finer polylines for finely divided edges, so samples are placed in true arc length.
    const std::uint32_t segments = pow2_at_least(std::max(kLengthSegments, 4 * n));
    if (segments > polylines[e].size() - 1 && !build_polyline(e, segments))
      return input_error(fmt::format("hex mesh: {}: the {} has nothing to project on", edge_text(e), dim_name(edge.on.dim)));
    const std::vector<Vec3> samples = arc_length_samples(polylines[e], n);
    auto& ids = edge_nodes[e];
    ids.resize(n + 1);
    ids.front() = corner_id[edge.nodes[0]];
    ids.back() = corner_id[edge.nodes[1]];
    const Classification on = edge.on.dim == 3 ? Classification{3, 0} : edge.on;
    for (std::uint32_t t = 1; t < n; ++t) {
      ids[t] = static_cast<std::uint32_t>(edge_first[e] + t - 1);
      Vec3 p = samples[t];
      Classification chosen = on;
      if (!project_on(projector, edge.on, edge.entities, p, &chosen))
        return input_error(fmt::format("hex mesh: {}: the {} has nothing to project on", edge_text(e), dim_name(edge.on.dim)));
      out.points[ids[t]] = p;
      out.point_on[ids[t]] = edge.on.dim == 3 ? on : chosen;
    }
    polylines[e] = {};
  }
  auto edge_node = [&](std::uint32_t e, std::uint32_t from, std::uint32_t t) {
    const auto& ids = edge_nodes[e];
    return blocks.edges[e].nodes[0] == from ? ids[t] : ids[ids.size() - 1 - t];
  };

  // --- Faces: grid (a, b), a along f0 -> f1, b along f0 -> f3; Coons patch of the 4 edges.
  callbacks.report_progress("hex: faces", 0.3);
  std::vector<std::vector<std::uint32_t>> face_nodes(blocks.faces.size());
  for (std::uint32_t f = 0; f < blocks.faces.size(); ++f) {
    const auto& fn = blocks.faces[f].nodes;
    const std::uint32_t nu = face_cells[f][0], nv = face_cells[f][1];
    auto& ids = face_nodes[f];
    ids.assign(std::size_t(nu + 1) * (nv + 1), UINT32_MAX);
    auto at = [&](std::uint32_t a, std::uint32_t b) -> std::uint32_t& { return ids[a + std::size_t(nu + 1) * b]; };
    for (std::uint32_t a = 0; a <= nu; ++a) {
      at(a, 0) = edge_node(face_edges[f][0], fn[0], a);
      at(a, nv) = edge_node(face_edges[f][2], fn[3], a);
    }
    for (std::uint32_t b = 0; b <= nv; ++b) {
      at(0, b) = edge_node(face_edges[f][3], fn[0], b);
      at(nu, b) = edge_node(face_edges[f][1], fn[1], b);
    }
    for (std::uint32_t b = 1; b < nv; ++b)
      for (std::uint32_t a = 1; a < nu; ++a) at(a, b) = static_cast<std::uint32_t>(face_first[f] + (a - 1) + std::size_t(nu - 1) * (b - 1));
  }
  std::vector<char> face_failed(blocks.faces.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks.faces.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f < r.end(); ++f) {
      const std::uint32_t nu = face_cells[f][0], nv = face_cells[f][1];
      const auto& ids = face_nodes[f];
      auto P = [&](std::uint32_t a, std::uint32_t b) -> const Vec3& { return out.points[ids[a + std::size_t(nu + 1) * b]]; };
      const Classification on = blocks.faces[f].on.dim == 2 ? blocks.faces[f].on : Classification{3, 0};
      for (std::uint32_t b = 1; b < nv; ++b)
        for (std::uint32_t a = 1; a < nu; ++a) {
          const double u = double(a) / nu, v = double(b) / nv;
          Vec3 p = (1 - v) * P(a, 0) + v * P(a, nv) + (1 - u) * P(0, b) + u * P(nu, b) -
                   ((1 - u) * (1 - v) * P(0, 0) + u * (1 - v) * P(nu, 0) + u * v * P(nu, nv) + (1 - u) * v * P(0, nv));
          Classification chosen = on;
          if (!project_on(projector, on, blocks.faces[f].surfaces, p, &chosen)) face_failed[f] = 1;
          const std::uint32_t id = ids[a + std::size_t(nu + 1) * b];
          out.points[id] = p;
          out.point_on[id] = chosen;
        }
    }
  });
  for (std::uint32_t f = 0; f < blocks.faces.size(); ++f)
    if (face_failed[f])
      return input_error(fmt::format("hex mesh: block face {} on surface {}: the surface has nothing to project on", f,
                                     blocks.faces[f].on.id));

  // --- Blocks: local grids from the faces, interior by 3D transfinite interpolation.
  callbacks.report_progress("hex: blocks", 0.5);
  out.blocks.resize(blocks.blocks.size());
  out.hexes.resize(num_hexes);
  out.hex_block.resize(num_hexes);
  std::uint64_t first_hex = 0;
  for (std::uint32_t b = 0; b < blocks.blocks.size(); ++b) {
    const Block& block = blocks.blocks[b];
    const auto n = cells[b];
    HexBlockGrid& grid = out.blocks[b];
    grid.cells = n;
    grid.first_hex = static_cast<std::uint32_t>(first_hex);
    const std::size_t sx = n[0] + 1, sy = n[1] + 1;
    grid.nodes.assign(sx * sy * (n[2] + 1), UINT32_MAX);
    auto node = [&](std::int64_t i, std::int64_t j, std::int64_t k) -> std::uint32_t& {
      return grid.nodes[std::size_t(i) + sx * (std::size_t(j) + sy * std::size_t(k))];
    };
    for (const LocalFace& lf : kLocalFaces) {
      std::array<std::uint32_t, 4> key{block.nodes[lf.corners[0]], block.nodes[lf.corners[1]], block.nodes[lf.corners[2]],
                                       block.nodes[lf.corners[3]]};
      std::sort(key.begin(), key.end());
      auto it = face_index.find(key);
      if (it == face_index.end())
        return internal_error(fmt::format("hex mesh: block {}: a face (corners {}, {}, {}, {}) is missing from the block faces", b,
                                          lf.corners[0], lf.corners[1], lf.corners[2], lf.corners[3]));
      const std::uint32_t f = it->second;
      const auto& fn = blocks.faces[f].nodes;
      // Grid positions in this block of the face's f0, f1, f3: they give its (a, b) axes here.
      std::array<Int3, 4> P;
      for (int q = 0; q < 4; ++q) {
        int c = -1;
        for (int k = 0; k < 4; ++k)
          if (block.nodes[lf.corners[k]] == fn[q]) c = lf.corners[k];
        if (c < 0) return internal_error(fmt::format("hex mesh: block {} and block face {} do not share their corners", b, f));
        P[q] = corner_position(c, n);
      }
      Int3 du, dv;
      for (int a = 0; a < 3; ++a) du[a] = P[1][a] - P[0][a], dv[a] = P[3][a] - P[0][a];
      const std::int64_t nu = std::abs(du[0]) + std::abs(du[1]) + std::abs(du[2]);
      const std::int64_t nv = std::abs(dv[0]) + std::abs(dv[1]) + std::abs(dv[2]);
      if (nu != face_cells[f][0] || nv != face_cells[f][1])
        return internal_error(fmt::format("hex mesh: block {} sees block face {} with other counts", b, f));
      const auto& ids = face_nodes[f];
      // Walk the face in block coordinates: the two axes other than lf.axis.
      const int ax1 = (lf.axis + 1) % 3, ax2 = (lf.axis + 2) % 3;
      Int3 X{};
      X[lf.axis] = lf.side ? n[lf.axis] : 0;
      for (X[ax2] = 0; X[ax2] <= std::int64_t(n[ax2]); ++X[ax2])
        for (X[ax1] = 0; X[ax1] <= std::int64_t(n[ax1]); ++X[ax1]) {
          std::int64_t a = 0, bb = 0;
          for (int c = 0; c < 3; ++c) a += (X[c] - P[0][c]) * du[c], bb += (X[c] - P[0][c]) * dv[c];
          a /= nu;
          bb /= nv;
          const std::uint32_t id = ids[std::size_t(a) + std::size_t(nu + 1) * std::size_t(bb)];
          std::uint32_t& slot = node(X[0], X[1], X[2]);
          if (slot != UINT32_MAX && slot != id)
            return internal_error(fmt::format("hex mesh: block {}: faces disagree on a shared node", b));
          slot = id;
        }
    }
    // Interior ids.
    for (std::uint32_t k = 1; k < n[2]; ++k)
      for (std::uint32_t j = 1; j < n[1]; ++j)
        for (std::uint32_t i = 1; i < n[0]; ++i)
          node(i, j, k) = static_cast<std::uint32_t>(block_first[b] + (i - 1) + std::uint64_t(n[0] - 1) * ((j - 1) + std::uint64_t(n[1] - 1) * (k - 1)));
    // Interior positions (slices in parallel; each writes its own nodes).
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(1, std::max<std::uint32_t>(n[2], 1)), [&](const tbb::blocked_range<std::uint32_t>& r) {
      for (std::uint32_t k = r.begin(); k < r.end(); ++k)
        for (std::uint32_t j = 1; j < n[1]; ++j)
          for (std::uint32_t i = 1; i < n[0]; ++i) {
            const double u = double(i) / n[0], v = double(j) / n[1], w = double(k) / n[2];
            const double U[2] = {1 - u, u}, V[2] = {1 - v, v}, W[2] = {1 - w, w};
            const std::uint32_t I[2] = {0, n[0]}, J[2] = {0, n[1]}, K[2] = {0, n[2]};
            auto X = [&](std::uint32_t a, std::uint32_t bq, std::uint32_t c) -> const Vec3& { return out.points[node(a, bq, c)]; };
            Vec3 p{0, 0, 0};
            for (int s = 0; s < 2; ++s)
              p = p + (U[s] * X(I[s], j, k) + V[s] * X(i, J[s], k) + W[s] * X(i, j, K[s]));
            for (int s = 0; s < 2; ++s)
              for (int t = 0; t < 2; ++t)
                p = p - (U[s] * V[t] * X(I[s], J[t], k) + U[s] * W[t] * X(I[s], j, K[t]) + V[s] * W[t] * X(i, J[s], K[t]));
            for (int s = 0; s < 2; ++s)
              for (int t = 0; t < 2; ++t)
                for (int q = 0; q < 2; ++q) p = p + (U[s] * V[t] * W[q]) * X(I[s], J[t], K[q]);
            const std::uint32_t id = node(i, j, k);
            out.points[id] = p;
            out.point_on[id] = Classification{3, 0};
          }
    });
    // Hexes, VTK order.
    for (std::uint32_t k = 0; k < n[2]; ++k)
      for (std::uint32_t j = 0; j < n[1]; ++j)
        for (std::uint32_t i = 0; i < n[0]; ++i) {
          const std::size_t h = first_hex + i + std::size_t(n[0]) * (j + std::size_t(n[1]) * k);
          out.hexes[h] = {node(i, j, k),         node(i + 1, j, k),         node(i + 1, j + 1, k),     node(i, j + 1, k),
                          node(i, j, k + 1),     node(i + 1, j, k + 1),     node(i + 1, j + 1, k + 1), node(i, j + 1, k + 1)};
          out.hex_block[h] = b;
        }
    // Boundary quads of this block.
    for (const LocalFace& lf : kLocalFaces) {
      std::array<std::uint32_t, 4> key{block.nodes[lf.corners[0]], block.nodes[lf.corners[1]], block.nodes[lf.corners[2]],
                                       block.nodes[lf.corners[3]]};
      std::sort(key.begin(), key.end());
      const BlockFace& face = blocks.faces[face_index.at(key)];
      if (face.blocks[1] != UINT32_MAX || face.on.dim != 2) continue;
      const int ax1 = (lf.axis + 1) % 3, ax2 = (lf.axis + 2) % 3;
      std::array<std::uint32_t, 3> c{};
      c[lf.axis] = lf.side ? n[lf.axis] - 1 : 0;
      for (c[ax2] = 0; c[ax2] < n[ax2]; ++c[ax2])
        for (c[ax1] = 0; c[ax1] < n[ax1]; ++c[ax1]) {
          const std::uint32_t h = static_cast<std::uint32_t>(first_hex + c[0] + std::size_t(n[0]) * (c[1] + std::size_t(n[1]) * c[2]));
          BoundaryQuad q;
          for (int v = 0; v < 4; ++v) q.nodes[v] = out.hexes[h][lf.hex_face[v]];
          q.hex = h;
          q.surface = SurfaceId(face.on.id);
          if (face.surfaces.size() > 1) {
            // Across a tangent join: the surface most of its nodes lie on.
            int most = 0;
            for (std::uint32_t s : face.surfaces) {
              int n_on = 0;
              for (int v = 0; v < 4; ++v) {
                const Classification& pc = out.point_on[q.nodes[v]];
                n_on += pc.dim == 2 && pc.id == s;
              }
              if (n_on > most) most = n_on, q.surface = SurfaceId(s);
            }
          }
          out.boundary.push_back(q);
        }
    }
    first_hex += std::uint64_t(n[0]) * n[1] * n[2];
    callbacks.report_progress("hex: blocks", 0.5 + 0.3 * (b + 1) / blocks.blocks.size());
  }
  std::stable_sort(out.boundary.begin(), out.boundary.end(), [](const BoundaryQuad& a, const BoundaryQuad& b) {
    return std::make_pair(a.surface.value, a.hex) < std::make_pair(b.surface.value, b.hex);
  });

  if (options.optimise) {
    auto ok = optimise_stage(mesh, geometry, projector, blocks, options, count, callbacks, out, passes);
    if (!ok) return ok.error();
  }
  if (options.smooth && options.smoothing_passes > 0) {
    callbacks.report_progress("hex: smoothing", 0.9);
    SmoothOptions smooth;
    smooth.passes = options.smoothing_passes;
    auto report = smooth_hex_mesh(out, projector, smooth, callbacks);
    if (!report.ok()) return report.error();
    if (passes) passes->smoothed = true, passes->smoothing = *report;
    callbacks.message(LogLevel::info, fmt::format("hex smoothing: {} passes, {} moves, min scaled Jacobian {:.4f} -> {:.4f}",
                                                  report->passes, report->moves, report->min_scaled_jacobian_before,
                                                  report->min_scaled_jacobian_after));
  }
  callbacks.report_progress("hex: done", 1.0);
  callbacks.message(LogLevel::info, fmt::format("hex mesh: {} hexes, {} nodes, {} boundary quads", out.hexes.size(),
                                                out.points.size(), out.boundary.size()));
  return out;
}

}  // namespace dualblock
