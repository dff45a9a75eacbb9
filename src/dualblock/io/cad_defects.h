#pragma once
// CAD defects that make tet meshing fragile: geometric vertices that (nearly) coincide, curves
// and surfaces tiny beside the part. Found on the current gmsh model, right after import.
#include <string>
#include <vector>

#include "dualblock/io/model.h"

namespace dualblock {

struct CadDefectOptions {
  // A distance, curve length or surface width below this fraction of the part's bounding-box
  // diagonal is a defect (a 300 mm part: 0.3 mm). Areas compare with its square.
  double relative = 1e-3;
  std::size_t max_reported = 200;  // per kind; counts stay exact
};

struct CadDefectScan {
  std::vector<CadDefect> defects;  // coincident vertices, then tiny curves, then tiny surfaces
  std::size_t coincident_vertices = 0, tiny_curves = 0, tiny_surfaces = 0;  // all of them
  double part_size = 0;  // bounding-box diagonal
  double threshold = 0;  // relative * part_size
};

// Scans the current gmsh model (the caller holds the gmsh session). Ids are dense indices into
// the sorted tags of each dimension, the ids `info --entities` and validity messages use.
// Cost: O(#vertices log #vertices + #curves + #surfaces) gmsh queries.
CadDefectScan find_cad_defects(const CadDefectOptions& options = {});

// One line per defect, for messages: "vertices 3 and 4 (tags 4, 5) 1e-05 apart at (10, 10, 0)".
std::string describe_cad_defect(const CadDefect& defect);

}  // namespace dualblock
