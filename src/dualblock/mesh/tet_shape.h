#pragma once
// Shape of a tetrahedron: its volume relative to its edge lengths, so that "flat" means the same
// for a part 1 mm or 1 km across and for any mesh size (an absolute volume threshold rejected
// well-shaped small tets of big parts and accepted flat ones of small parts).
#include <array>
#include <cstdint>
#include <vector>

#include "dualblock/core/vec3.h"

namespace dualblock {

// 6√2·|V| / l_rms³ (l_rms: root mean square of the six edge lengths): 1 for the regular tet,
// 0 for a flat one, scale-free. Zero-length edges all round give 0. O(1).
double tet_shape(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// A tet whose shape is at most this is flat: its height is below about 1e-10 of its edges, which
// is near the rounding of the coordinates themselves (nothing downstream can use it).
inline constexpr double kFlatTetShape = 1e-10;
// Below this a tet is a sliver worth counting in the report (gmsh's optimiser aims above 0.3).
inline constexpr double kSliverTetShape = 1e-3;

struct TetShapeSummary {
  double min_shape = 1;               // over all tets (1 when there are none)
  std::size_t min_shape_tet = 0;      // the tet that has it
  std::size_t slivers = 0;            // tets with shape < kSliverTetShape (flat ones included)
  std::vector<std::size_t> flat;      // tets with shape <= flat_shape, ascending (at most max_listed)
  std::size_t flat_count = 0;         // all of them
};

// points: #V; tets: #T by 4 indices (checked in range by the caller). Cost: O(#T).
TetShapeSummary summarise_tet_shapes(const std::vector<Vec3>& points, const std::vector<std::array<std::uint32_t, 4>>& tets,
                                     double flat_shape = kFlatTetShape, std::size_t max_listed = 16);

}  // namespace dualblock
