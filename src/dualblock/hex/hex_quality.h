#pragma once
// Quality of a HexMesh: the scaled Jacobian of every hex as Verdict (and so VTK's
// vtkMeshQuality::HexScaledJacobian) defines it, summary statistics, and how far the boundary
// nodes lie from the geometry they are classified on.
#include <array>
#include <cstdint>
#include <vector>

#include "dualblock/core/vec3.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

// What Verdict returns for a hex with a zero-length edge (or zero principal axis): VERDICT_DBL_MAX.
inline constexpr double kDegenerateScaledJacobian = 1e30;

// Verdict's hex scaled Jacobian of 8 corners in VTK order: the minimum over 9 points of
// det(a, b, c) / (|a| |b| |c|), where (a, b, c) are the three edges leaving each corner (in the
// corner's right-handed order) and, at the centre, the three principal axes (sum of the four
// corners of the +i face minus those of the -i face, and so on). 1 for a parallelepiped with
// right angles, negative when inverted. Any zero-length vector gives kDegenerateScaledJacobian,
// as Verdict does. O(1).
double verdict_hex_scaled_jacobian(const std::array<Vec3, 8>& corners);

inline constexpr int kQualityHistogramBins = 20;

struct HexQuality {
  std::vector<double> scaled_jacobian;  // per hex (Verdict's value, degenerate ones included)
  // Over the non-degenerate hexes (0 when there are none):
  double min_scaled_jacobian = 0;
  double mean_scaled_jacobian = 0;
  // Bin b counts the non-degenerate hexes with scaled Jacobian in [-1 + 0.1 b, -1 + 0.1 (b + 1)),
  // the last bin also holds exactly 1 (values past [-1, 1], which rounding can give, go to the end bins).
  std::array<std::uint32_t, kQualityHistogramBins> histogram{};
  std::uint32_t inverted = 0;    // hexes with scaled Jacobian <= 0, degenerate ones included
  std::uint32_t degenerate = 0;  // hexes with a zero-length edge or axis (value kDegenerateScaledJacobian)
  // Largest distance from a node classified on a curve or surface to that entity (through the
  // projector), or on a geometric vertex to that vertex. 0 without a projector.
  double max_boundary_distance = 0;
};

// Cost: O(#hexes) plus one projection per boundary node. Parallel; identical for any thread count.
HexQuality measure_hex_quality(const HexMesh& mesh, const BoundaryProjector* projector);

}  // namespace dualblock
