#pragma once
// Pictures of a session for report.html: inline SVG (no script, no external file) of the block
// structure and the hex mesh, each from two opposite standard views, drawn as flat-shaded polygons
// sorted back to front (painter's algorithm), the singular lines on top of the blocks.
// Each boundary face is drawn in exactly one of the two views (the one it faces; a face seen edge-on
// goes to the second), so a picture holds as many polygons as the surface has faces.
#include <cstddef>
#include <string>
#include <vector>

#include "dualblock/blocks/block_structure.h"
#include "dualblock/hex/hex_mesh.h"
#include "dualblock/mesh/tet_mesh.h"
#include "dualblock/singularity/singularity_graph.h"

namespace dualblock {

struct SessionState;

struct ReportPictureOptions {
  int width = 460, height = 345;  // pixels of one view
  // A hex mesh with more boundary quads than this is not drawn (the picture says so): an SVG of
  // millions of polygons is too heavy for a report page.
  std::size_t max_quads = 250'000;
};

struct Picture {
  std::string svg;            // one <svg> element holding both views (and the legend); empty: nothing to draw
  std::size_t polygons = 0;   // faces drawn, both views together
  std::size_t polylines = 0;  // singular lines drawn, both views together
};

// The blocks' boundary faces, one colour per block, and the singular lines of `singularities`
// (their tets' centroids in `mesh`) when both are given. Cost: O(F log F) for F faces.
Picture draw_blocks_picture(const BlockStructure& blocks, const TetMesh* mesh, const SingularityGraph* singularities,
                            const ReportPictureOptions& options = {});

// The hex mesh's boundary quads, each coloured by the scaled Jacobian of its hex (#hexes; a
// non-positive one red), with the colour legend. Cost: O(Q log Q) for Q boundary quads.
Picture draw_hex_picture(const HexMesh& mesh, const std::vector<double>& scaled_jacobian,
                         const ReportPictureOptions& options = {});

struct ReportPictures {
  Picture blocks, hex;
};
// Both pictures of the session's current stages (empty where the stage has not run).
ReportPictures draw_report_pictures(const SessionState& state, const ReportPictureOptions& options = {});

}  // namespace dualblock
