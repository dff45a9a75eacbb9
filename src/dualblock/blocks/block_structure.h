#pragma once
// Primal hexahedral blocks from the dual structure (paper section 5).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/dual/block_topology.h"
#include "dualblock/dual/dual_structure.h"
#include "dualblock/geometry/projection.h"

namespace dualblock {

// One primal node per dual zone.
struct PrimalNode {
  std::uint32_t zone = 0;
  Vec3 position{};
  // Where it lies: on its geometric vertex (dim 0), projected on its curve (1) or surface (2),
  // or at the zone's centre (3).
  Classification on{};
};

struct Block {
  // Primal node indices in VTK hexahedron order (0-1-2-3 bottom, 4-5-6-7 top, right-handed).
  std::array<std::uint32_t, 8> nodes{};
  std::uint32_t dual_node = 0;      // index into DualStructure::nodes
  double min_corner_jacobian = 0;   // scaled, over the 8 corners (1 for a cube)
};

struct BlockFace {
  std::array<std::uint32_t, 4> nodes{};  // as in the first block that has it
  std::array<std::uint32_t, 2> blocks{kInvalidIndex, kInvalidIndex};
  Classification on{};  // dim 2: on that surface; dim 3: interior
  // dim 2: the surfaces it lies on, `on.id` first: one, or several joined by smooth curves (a face
  // across a tangent join, e.g. a tube and the plane tangent to it); points go to the nearest.
  std::vector<std::uint32_t> surfaces;
};

struct BlockEdge {
  std::array<std::uint32_t, 2> nodes{};  // lower index first
  Classification on{};  // dim 1 curve, 2 surface, 3 interior
  // The entities of dimension on.dim it lies on, `on.id` first: one, or (dim 1) two sharp curves
  // continuing each other through a vertex that is not a corner (an arc and the straight edge it is
  // tangent to), or (dim 2) the surfaces of the boundary face holding it (see BlockFace::surfaces).
  std::vector<std::uint32_t> entities;
};

struct BlockStructure {
  std::vector<PrimalNode> nodes;  // one per zone; only those used by blocks are counted as block nodes
  std::vector<Block> blocks;
  std::vector<BlockFace> faces;
  std::vector<BlockEdge> edges;
  bool conforming = false;
  std::vector<std::string> conformity_problems;
  double min_corner_jacobian = 0;

  std::size_t used_nodes() const;
  std::size_t boundary_faces() const;
};

// Primal nodes, then one block per dual node from the 8 zones around it (the 8 nearest among the
// zones whose labels hold the node's three sheets: the distance rule of section 5.3), ordered by
// the octant of each zone relative to the three sheets there, then faces, edges, conformity.
// Errors (input errors, naming the dual node and why): fewer than 8 zones around a node, zones that
// do not fill the 8 octants.
// Cost: assemble_block_topology's, then as the overload below.
Expected<BlockStructure> extract_blocks(const TetMesh& mesh, const GeometryModel& geometry,
                                        const BoundaryProjector& projector, const std::vector<SheetRef>& sheets,
                                        const DualStructure& dual);
// The same from the topology `check` assembled (ValidityReport::topology): the blocks are its blocks.
// With `locator`, the straight interior block edges, interior face centres and block centres are
// tested to lie in the part: one that leaves it (a block across a hole or an arch opening) is a
// conformity problem.
// Cost: O(#boundary faces) for the zones' boundary patches, a projection per zone for its node,
// O(#blocks log #blocks) for faces and edges, a boundary-facet projection per node of a boundary
// face on no single surface; with `locator`, O(#blocks log #T) more.
Expected<BlockStructure> extract_blocks(const TetMesh& mesh, const GeometryModel& geometry,
                                        const BoundaryProjector& projector, const DualStructure& dual,
                                        const BlockTopology& topology, const TetLocator* locator = nullptr);

// Scaled Jacobian at the 8 corners of a hex (VTK order): min over corners of det(e1,e2,e3)/(|e1||e2||e3|).
double hex_min_scaled_jacobian(const std::array<Vec3, 8>& corners);
// hex_min_scaled_jacobian of each hex of a flat array (#H by 8 ids into points, VTK order). Cost: O(#H).
std::vector<double> hex_min_scaled_jacobians(const std::vector<Vec3>& points,
                                             const std::vector<std::array<std::uint32_t, 8>>& hexes);

}  // namespace dualblock
