#include "dualblock/geometry/geometry_model.h"

#include <algorithm>

namespace dualblock {

const char* to_string(CurveKind kind) {
  switch (kind) {
    case CurveKind::sharp: return "sharp";
    case CurveKind::smooth: return "smooth";
    case CurveKind::seam: return "seam";
  }
  return "unknown";
}

std::size_t GeometryModel::count_curves(CurveKind kind) const {
  return static_cast<std::size_t>(
      std::count_if(curves.begin(), curves.end(), [kind](const GeomCurve& c) { return c.kind == kind; }));
}

}  // namespace dualblock
