#pragma once
// The hex mesh of a BlockStructure: edge discretisation on the geometry, transfinite (Coons)
// interpolation of block faces and volumes, projection of boundary nodes, optional smoothing.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dualblock/blocks/block_structure.h"
#include "dualblock/core/error.h"
#include "dualblock/core/log.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/hex/hex_mesh.h"
#include "dualblock/hex/optimise_hex_mesh.h"
#include "dualblock/hex/refine_hex_mesh.h"
#include "dualblock/hex/smooth_hex_mesh.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct HexMeshOptions {
  // At most one of them. size: target cell size, count per chord = max(1, round(mean chord edge
  // length / size)); cells: the same count on every block edge. Neither: size = mean block edge
  // length (arc length on the geometry) / 4, so about 4 cells per block edge.
  std::optional<double> size;
  std::optional<std::uint32_t> cells;
  bool smooth = true;
  int smoothing_passes = 5;
  // Untangling and quality optimisation (optimise_hex_mesh), before the guarded smoothing.
  bool optimise = true;
  HexOptimiseOptions optimisation;
  // Multilevel generation (with optimise): the blocks meshed first at `coarse_cells` per block edge
  // (at most the target's count on each), that mesh optimised with `coarse_target_quality` as its
  // target (1: every node), and the target's nodes interpolated in it (refine_from_coarse): the
  // coarse optimised mesh is the block-level geometry. That start is used unless it is worse than
  // the TFI (more inverted hexes, or as many and a lower minimum), then optimised where it needs it.
  // At a flat block angle (find_flat_block_angles) the result is erratic, so more starts are
  // optimised and the best result kept (fewest inverted, then the highest minimum): while the best
  // is inverted or below `coarse_retry_below`, the multilevel start again with the boundary nodes of
  // those blocks fixed on the coarse level (S7 at cells 14: 0.20 against 0.01); while it is inverted
  // or below `single_level_below`, the TFI. coarse_cells 0: no coarse level (TFI, then optimisation).
  std::uint32_t coarse_cells = 4;
  double coarse_target_quality = 0.5;
  double coarse_retry_below = 0.3;
  double single_level_below = 0.05;
  RefineOptions refine;
  // Cell count per block edge (indexed as BlockStructure::edges; opposite edges of a face equal), as
  // the coarse level uses; empty: from size or cells.
  std::vector<std::uint32_t> edge_counts;
  std::uint64_t max_hexes = 200'000'000;  // refuse (an input error) larger meshes
};

// Nodes are created once per block corner, block edge sample and block face sample, so blocks
// sharing a face share its nodes (conforming by construction). Numbering: the used primal nodes in
// index order, then the interior samples of each block edge (edge order, from edge.nodes[0]), of
// each block face (face order, row by row in the face's own node order), of each block.
// Edges on a curve follow the curve, those on a surface follow the surface (midpoint subdivision
// projected on the entity, then samples equally spaced in arc length and projected); interior
// edges are straight. Interior nodes of boundary faces are projected on their surface.
// `mesh` is the tet mesh the projector and geometry belong to (kept for a future size field).
// Errors: option errors (both size and cells, cells 0, size not positive, negative passes), an
// empty or non-conforming block structure, a collapsed block or zero-length edge, an edge or face
// whose entity cannot be projected on, a mesh over max_hexes; each names the block, face or edge.
// Cost: O(#points) interpolation plus O(#boundary points) projections; optimisation and smoothing
// as optimise_hex_mesh and smooth_hex_mesh. `passes`, when given, receives their reports.
// What ran after the interpolation, with its figures.
struct HexMeshPasses {
  // find_flat_block_angles: blocks that no optimisation can mesh validly (checked before meshing).
  std::vector<std::string> block_angle_problems;
  bool optimised = false;
  // The kept start's optimisation: its passes start with "multilevel" when it came from a coarse
  // level; its "before" figures are the TFI mesh's.
  HexOptimiseReport optimisation;
  std::uint64_t coarse_hexes = 0;  // hexes of the kept start's coarse level (0: the TFI start kept)
  // The last coarse level's optimisation and the mesh interpolated from it (when one ran).
  HexOptimiseReport coarse_optimisation;
  std::uint32_t refined_inverted = 0;
  double refined_min_scaled_jacobian = 0, refined_mean_scaled_jacobian = 0;
  // Wall-clock seconds summed over the starts (benchmarks only): the coarse levels (meshing and
  // optimisation), the interpolations from them, the optimisations of the target mesh.
  double coarse_seconds = 0, refine_seconds = 0, optimise_seconds = 0;
  bool smoothed = false;
  SmoothReport smoothing;
};

Expected<HexMesh> generate_hex_mesh(const TetMesh& mesh, const GeometryModel& geometry,
                                    const BoundaryProjector& projector, const BlockStructure& blocks,
                                    const HexMeshOptions& options, const Callbacks& callbacks = {},
                                    HexMeshPasses* passes = nullptr);

}  // namespace dualblock
