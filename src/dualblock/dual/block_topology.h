#pragma once
// The blocks' topology from the dual structure alone (paper sections 5.2-5.3): the 8 zones around
// each dual node by octant, the block faces they make, and the zones no block reaches. It is purely
// combinatorial (no node placement), so `check` runs it and `blocks` builds on the same result: a
// structure `check` calls valid never fails in `blocks` for a structural reason.
#include <array>
#include <cstdint>
#include <vector>

#include "dualblock/dual/dual_structure.h"
#include "dualblock/dual/violation.h"

namespace dualblock {

struct TopologyBlock {
  // The zones at the 8 corners, in VTK hexahedron order: octant (i, j, k) of the node's three sheets
  // (i + 2j + 4k: positive side of each sheet, right-handed) goes to corner {0,1,3,2,4,5,7,6}[octant].
  std::array<std::uint32_t, 8> zones{};
  std::uint32_t dual_node = 0;                // the node it is built from (the largest of its crossing)
  std::vector<std::uint32_t> merged_nodes;    // other dual nodes of the same crossing (sorted)
  double crossing_angle_deg = 90;             // smallest angle between two of its sheets at the node
};

struct BlockTopology {
  std::vector<TopologyBlock> blocks;          // by dual node
  std::vector<BlockId> node_block;            // #dual nodes: its block, invalid when it has none
  std::vector<Violation> problems;            // rules 9, 10 and 11 (see Violation), by rule then node
  std::vector<std::uint32_t> uncovered_zones; // zones that are a corner of no block (sorted)
};

struct BlockTopologyOptions {
  // Sheets crossing at less than this give a block corner flatter than any mesh can repair (the
  // corner's scaled Jacobian is at most the sine of the angle): a violation.
  double min_crossing_angle_deg = 12.0;
  // A corner zone must come within this many edge lengths (mean edge of the node's tets) of the
  // node's tets; a farther one belongs to another crossing and the octant is empty here.
  double max_corner_distance_edges = 6.0;
};

// For each dual node: the zones bounded by its three sheets, the 8 nearest (section 5.3), each put
// in its octant by the side of each sheet it lies on (read from the sheet's cuts on edges with an
// end in the zone, nearest the node). Nodes of the same three sheets with the same 8 zones are one
// crossing split into several tet clusters: one block. Problems: fewer than 8 zones, a far or a
// repeated octant, sheets crossing too shallowly (rule 9); a face of more than two blocks, two blocks
// on one set of zones (rule 10); zones in no block (rule 11, only when some dual node exists).
// Cost: O(#nodes x (#zone vertices of the candidate zones + #cuts of its sheets)).
BlockTopology assemble_block_topology(const TetMesh& mesh, const std::vector<SheetRef>& sheets, const DualStructure& dual,
                                      const BlockTopologyOptions& options = {});

}  // namespace dualblock
