#pragma once
// Node-based optimisation of a HexMesh on its geometry: untangling, then quality.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/core/log.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

struct HexOptimiseOptions {
  // Hexes with a Verdict scaled Jacobian below this seed the quality region; the region is
  // their nodes plus `rings` layers of hexes around them. 1 optimises every node that can move.
  double target_quality = 0.5;
  int rings = 2;
  // Untangling runs on the nodes of the inverted hexes plus `untangle_rings` layers of hexes. While
  // hexes stay inverted, up to `max_retries` more attempts alternate: around the hexes left on
  // twice the rings, then from the interpolated mesh again (a restart), each lowering the
  // regulariser faster than the one before.
  int untangle_rings = 3;
  int max_retries = 2;
  int untangle_iterations = 60;  // regulariser updates (one Gauss-Seidel sweep each) at most
  // Untangling stops when the count of inverted hexes has not dropped for this many updates.
  int stall_iterations = 8;
  int quality_sweeps = 15;        // barrier sweeps at most; they stop when the energy stalls
  int lift_sweeps = 50;           // pattern-search sweeps on the hexes left below target_quality
  // Weight of the volume term against the shape term (Garanzha et al.'s theta).
  double volume_weight = 0.5;
  // Per point (may be empty): 1 keeps the point where it is (as a point on a geometric vertex).
  std::vector<char> fixed;
};

struct HexOptimiseReport {
  std::vector<std::string> passes;  // what ran, in order: "untangle", "quality", "lift"
  int restarts = 0;                 // untangling restarts from the interpolated mesh
  int untangle_iterations = 0;      // over all attempts
  int quality_sweeps = 0;
  std::size_t region_nodes = 0;     // movable nodes of the last attempt
  std::size_t moves = 0;            // accepted node moves
  // Verdict's scaled Jacobian over the whole mesh (degenerate hexes counted as inverted, not in min/mean).
  std::uint32_t inverted_before = 0, inverted_after = 0;
  double min_scaled_jacobian_before = 0, min_scaled_jacobian_after = 0;
  double mean_scaled_jacobian_before = 0, mean_scaled_jacobian_after = 0;
  // Wall-clock seconds per stage (for benchmarks; not deterministic, not in the session report).
  double untangle_seconds = 0, quality_seconds = 0, lift_seconds = 0;
};

// Moves the nodes around the inverted, then the poor, hexes to minimise, over 9 frames per hex (the 8
// corner frames and the centre's principal axes, the Jacobians Verdict's scaled Jacobian takes the
// minimum over), the energy of Garanzha, Kaporin, Kudryavtseva, Protais, Ray and Sokolov ("Foldover-
// free maps in 50 lines of code", 2021): f = (1 - t) |T|^2 / (3 chi(D)^(2/3)) + t (D^2 + 1) / (2 chi(D)),
// T = J W^-1 the frame against its target (right angles, the hex's mean edge length per axis),
// D = det T, chi(D, e) = (D + sqrt(e^2 + D^2)) / 2.
// "untangle" (only when a hex is inverted), on the inverted hexes and untangle_rings layers around
// them: e is lowered after each sweep from the worst D and the energy decrease (the paper's rule)
// until every frame is positive, or the inverted count stalls; retries as HexOptimiseOptions says,
// the best attempt kept. "quality", on the hexes below target_quality and `rings` layers: e = 0, a barrier
// infinite on inverted frames, so no sweep inverts a hex; sweeps stop when the energy stalls; a move
// may not lower the worst hex around the node below min(target_quality, its value before).
// "lift": a pattern search per node of the hexes still below target_quality that only raises the
// worst Verdict scaled Jacobian around the node (valid hexes stay valid).
// Each node moves by a damped Newton step in its free directions: volume nodes in space, surface
// nodes in their tangent plane then projected on their surface, curve nodes along the curve then
// projected on it; nodes on geometric vertices stay. A move is kept only if the node's energy drops.
// Deterministic: nodes coloured greedily in index order (no two of a colour share a hex), colours
// swept in order, parallel within one, sums taken serially: the same result for any thread count.
// Errors: options out of range, point_on not matching points, a hex referring to a missing point or
// a point classified on a missing entity.
// Cost per sweep: O(region nodes * hexes per node * 5 frames * line-search steps) plus one
// projection per boundary trial; O(#hexes) for the quality before and after.
Expected<HexOptimiseReport> optimise_hex_mesh(HexMesh& mesh, const BoundaryProjector& projector,
                                              const HexOptimiseOptions& options = {}, const Callbacks& callbacks = {});

}  // namespace dualblock
