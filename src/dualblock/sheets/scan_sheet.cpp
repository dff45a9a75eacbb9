// scan and snap: a field-sheet pick traced at offsets along its axis (see scan_sheet.h).
#include "dualblock/sheets/scan_sheet.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "dualblock/sheets/sheet_engine.h"

namespace dualblock {
namespace {

double mean_edge_length(const TetMesh& mesh, TetId t) {
  double sum = 0;
  for (const auto& lv : kLocalEdgeVertices) sum += norm(mesh.point(mesh.tet_vertex(t, lv[0])) - mesh.point(mesh.tet_vertex(t, lv[1])));
  return sum / 6.0;
}

std::array<double, 6> cut_bbox(const DualSheet& sheet) {
  std::array<double, 6> box{};
  if (sheet.cuts.empty()) return box;
  Vec3 lo = sheet.cuts.front().point, hi = lo;
  for (const EdgeCut& c : sheet.cuts)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c.point[k]), hi[k] = std::max(hi[k], c.point[k]);
  return {lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
}

// Traces at point + offsets[i] * axis (in parallel; each trace is sequential and writes its own slot).
std::vector<Expected<DualSheet>> trace_offsets(const TetMesh& mesh, const FrameField& field,
                                               const SingularityGraph& singularities, const TetLocator& locator,
                                               const Vec3& point, const Vec3& axis, const std::vector<double>& offsets,
                                               const SheetOptions& options) {
  std::vector<Expected<DualSheet>> out(offsets.size(), input_error(""));
  tbb::parallel_for(std::size_t(0), offsets.size(), [&](std::size_t i) {
    out[i] = trace_sheet(mesh, field, singularities, locator, point + offsets[i] * axis, axis, options);
  });
  return out;
}

}  // namespace

std::optional<double> SheetScan::nearest_closed() const {
  std::optional<double> best;
  for (const ScanEntry& e : entries)
    if (e.traced && e.status == SheetStatus::closed && (!best || std::abs(e.offset) < std::abs(*best))) best = e.offset;
  return best;
}

Expected<SheetScan> scan_sheet(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                               const TetLocator& locator, const Vec3& point, const Vec3& direction,
                               const ScanOptions& scan, const SheetOptions& options) {
  if (!(scan.range >= 0 && std::isfinite(scan.range)))
    return input_error(fmt::format("the scan's range must be a finite distance >= 0, got {}", scan.range));
  if (!(scan.step >= 0 && std::isfinite(scan.step)))
    return input_error(fmt::format("the scan's step must be a positive distance, got {}", scan.step));
  auto pick = trace_sheet(mesh, field, singularities, locator, point, direction, options);
  if (!pick) return pick.error();
  SheetScan result;
  result.point = point;
  result.direction = normalized(direction);
  result.axis = pick->start_normal;
  result.step = scan.step > 0 ? scan.step : mean_edge_length(mesh, pick->start_tet);
  const double k_max = std::floor(scan.range / result.step + 1e-9);
  if (2 * k_max + 1 > static_cast<double>(scan.max_offsets))
    return input_error(fmt::format("the scan would trace {:.0f} offsets (range {:g} / step {:g} each way), more than {}: "
                                   "give a larger step or a smaller range",
                                   2 * k_max + 1, scan.range, result.step, scan.max_offsets));
  const long k = static_cast<long>(k_max);
  std::vector<double> offsets;
  for (long i = -k; i <= k; ++i) offsets.push_back(static_cast<double>(i) * result.step);
  std::vector<Expected<DualSheet>> sheets =
      trace_offsets(mesh, field, singularities, locator, point, result.axis, offsets, options);
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    ScanEntry e;
    e.offset = offsets[i];
    e.at = point + offsets[i] * result.axis;
    // Offset 0 is the pick itself, traced with the requested direction above.
    const Expected<DualSheet>& s = offsets[i] == 0 ? pick : sheets[i];
    if (!s) {
      e.error = s.error().message;
    } else {
      e.traced = true;
      e.status = s->status;
      e.tets = s->tets().size();
      e.stops = s->stops;
      e.bbox = cut_bbox(*s);
      e.axis = s->start_normal;
    }
    result.entries.push_back(std::move(e));
  }
  return result;
}

Expected<DualSheet> trace_sheet_snapped(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                                        const TetLocator& locator, const Vec3& point, const Vec3& direction,
                                        double radius, const SheetOptions& options) {
  if (!(radius > 0 && std::isfinite(radius)))
    return input_error(fmt::format("'snap' must be a positive distance, got {}", radius));
  // Only a closing sheet is kept from a try: every trace ends at its first stop (the verdict), and the
  // pick's own sheet is traced whole again when no offset closes.
  SheetOptions verdict_options = options;
  verdict_options.end_at_first_stop = true;
  auto pick = trace_sheet(mesh, field, singularities, locator, point, direction, verdict_options);
  if (!pick) return pick.error();
  SheetSnap snap;
  snap.radius = radius;
  snap.picked = point;
  // A quarter edge: closing windows narrower than an edge (a sheet threading between two lines) are seen.
  snap.step = std::max(mean_edge_length(mesh, pick->start_tet) / 4, radius / 64);
  snap.tried = 1;
  if (pick->status == SheetStatus::closed) {
    snap.offset = 0.0;
    pick->snap = snap;
    return pick;
  }
  // 0, +s, -s, +2s, ... in batches of 8 (in parallel); the first closing one in that order wins.
  std::vector<double> order;
  for (int i = 1; i * snap.step <= radius * (1 + 1e-9); ++i) order.insert(order.end(), {i * snap.step, -i * snap.step});
  const Vec3 axis = pick->start_normal;
  for (std::size_t begin = 0; begin < order.size(); begin += 8) {
    const std::vector<double> batch(order.begin() + static_cast<long>(begin),
                                    order.begin() + static_cast<long>(std::min(order.size(), begin + 8)));
    std::vector<Expected<DualSheet>> sheets =
        trace_offsets(mesh, field, singularities, locator, point, axis, batch, verdict_options);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      ++snap.tried;
      if (!sheets[i] || sheets[i]->status != SheetStatus::closed) continue;
      DualSheet sheet = std::move(*sheets[i]);
      snap.offset = batch[i];
      sheet.snap = snap;
      sheet.warnings.insert(sheet.warnings.begin(), pick->warnings.begin(), pick->warnings.end());
      return sheet;
    }
  }
  if (pick->partial && !options.end_at_first_stop) {
    pick = trace_sheet(mesh, field, singularities, locator, point, direction, options);
    if (!pick) return pick.error();
  }
  pick->snap = snap;
  pick->warnings.push_back(fmt::format("no offset within {:g} of the pick along its axis closes (snap tried {} offsets "
                                       "{:g} apart); the pick's own sheet is kept, stopped",
                                       radius, snap.tried, snap.step));
  return pick;
}

}  // namespace dualblock
