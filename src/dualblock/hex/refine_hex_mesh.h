#pragma once
// Multilevel hex generation: the node positions of a fine hex mesh from an optimised coarse mesh of
// the same blocks (the coarse mesh gives the block-level geometry the fine one interpolates).
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

struct RefineOptions {
  // Tensor-product Catmull-Rom interpolation of the coarse block grid (C1 inside a block, exact at
  // the coarse nodes); false: trilinear in each coarse hex. Catmull-Rom overshoots where the coarse
  // spacing varies (S7 at cells 8: 18 hexes inverted after interpolation, trilinear 2), so off.
  bool smooth = false;
};

// `coarse` and `fine` mesh the same BlockStructure (the same blocks, in the same order, corner
// nodes first, classified alike); only fine.points change. Each fine node of block b at grid point
// (i, j, k) of n cells is placed at the coarse block grid's interpolation at (i m0 / n0, j m1 / n1,
// k m2 / n2) (m: the coarse cells). Then the nodes on a curve or surface are projected on it
// (point_on; on a block edge or face across several curves or surfaces, on the nearest of those that
// its coarse points inside the same edge or face lie on, point_on naming it), and the displacement this gives is carried inward by transfinite interpolation: block
// edges, then block faces (Coons patch of their edges' displacement, then projected when on a
// surface), then block interiors (3D TFI of their faces'), so a layer of hexes along a curved
// surface keeps its thickness. A node shared by blocks is placed once, by the first block holding
// it: deterministic for any thread count.
// Errors: the meshes not matching (block count, a block coarser in fine than in coarse, a corner
// node differing), a node that cannot be projected on its entity.
// Cost: O(#fine nodes * 64) interpolation plus one projection per fine boundary node.
Status refine_from_coarse(const HexMesh& coarse, const BoundaryProjector& projector, HexMesh& fine,
                          const RefineOptions& options = {});

}  // namespace dualblock
