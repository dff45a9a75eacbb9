#pragma once
// Picks that close: one field-sheet pick traced over a range of offsets along its axis (`scan`), and
// the nearest closing offset to a pick within a radius (`sheet`'s `snap`). A sheet that stops on a
// singular line usually closes a few edge lengths to one side; these say where.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/sheets/dual_sheet.h"

namespace dualblock {

struct ScanOptions {
  double range = 0;  // offsets in [-range, range] along the axis (model units, >= 0)
  double step = 0;   // between offsets; 0: the mean edge length of the picked tet
  std::size_t max_offsets = 401;  // bound on the traces of one scan (2 * range / step + 1)
};

// One offset of a scan: the sheet traced from point + offset * axis with direction `axis`.
struct ScanEntry {
  double offset = 0;
  Vec3 at{};
  bool traced = false;  // false: no sheet (the point is outside the part or in a singular tet): `error` says why
  std::string error;
  SheetStatus status = SheetStatus::stopped;
  std::size_t tets = 0;
  std::vector<SheetStop> stops;       // as DualSheet::stops (boundary_layer_end never occurs for field sheets)
  std::array<double, 6> bbox{};       // of the sheet's cuts: xmin, ymin, zmin, xmax, ymax, zmax
  Vec3 axis{};                        // the frame axis taken there
};

struct SheetScan {
  Vec3 point{}, direction{};  // the pick and its requested direction (unit)
  Vec3 axis{};                // the frame axis at the pick closest to `direction`: the scan's line
  double step = 0;
  std::vector<ScanEntry> entries;  // by increasing offset
  std::optional<double> nearest_closed() const;  // the closing offset of smallest |offset| (ties: the negative)
};

// Traces the pick at every offset k * step, |k * step| <= range (offset 0 included), each from
// point + offset * axis with the pick's axis as direction (so each takes the frame axis there that is
// closest to the pick's). Errors: the pick itself is outside the part or singular (as trace_sheet), a
// zero direction, a range or step not finite and positive (range may be 0), more than max_offsets
// offsets (the message gives the count). Cost: (2 range / step + 1) traces, run in parallel (each is
// sequential, so the result does not depend on the thread count).
Expected<SheetScan> scan_sheet(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                               const TetLocator& locator, const Vec3& point, const Vec3& direction,
                               const ScanOptions& scan, const SheetOptions& options = {});

// The sheet of the closing offset nearest to the pick within `radius` along its axis, trying 0, +s, -s,
// +2s, -2s, ... with s = max(h / 4, radius / 64) (h: the picked tet's mean edge length), so at most 129
// traces. DualSheet::snap records what was tried and taken; when no offset closes, the pick's own
// (stopped) sheet is returned with a warning. Errors: as trace_sheet at the pick; a radius not finite
// and positive.
Expected<DualSheet> trace_sheet_snapped(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                                        const TetLocator& locator, const Vec3& point, const Vec3& direction,
                                        double radius, const SheetOptions& options = {});

}  // namespace dualblock
