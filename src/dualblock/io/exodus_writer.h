#pragma once
// Exodus II (netCDF, through Debian's libexodusii) of a hex mesh: what Cubit writes and MOOSE,
// Sierra and many FEM codes read.
#include <filesystem>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

// One netCDF 64-bit-offset file (no HDF5) holding:
//  - the nodes (double coordinates) in mesh order;
//  - per block b an element block of id b + 1, type HEX8, named "block_<b>" (VTK's hexahedron
//    order is Exodus's), its hexes in mesh order; the element map gives each element its hex
//    index + 1, so element ids are the mesh's hexes;
//  - per surface s of the boundary quads a side set of id s + 1 named hex_surface_name(s, geometry)
//    (element, Exodus side 1-6), in the order of mesh.boundary; quads on no surface go to one set
//    "surface_unassigned" of the next id;
//  - with `geometry`, per curve c a node set of id c + 1 named "curve_<source_tag>" (or
//    "curve_<c>") of the nodes classified on the curve and on its end vertices (sorted); a curve
//    holding no node (a seam the hex mesh does not follow) has no set;
//  - with `scaled_jacobian` (#hexes), an element variable "scaled_jacobian" at one time step, 0.
// Written in a private folder and renamed over `path`: nothing is left at `path` on error.
// libexodusii keeps global state, so calls are serialised. O(#points + #hexes + #quads).
Status write_hex_exodus(const std::filesystem::path& path, const HexMesh& mesh, const GeometryModel* geometry,
                        const std::vector<double>* scaled_jacobian);

}  // namespace dualblock
