#pragma once
// Model: a loaded part — its tet mesh, its geometry and classification, and what the file
// carried for later stages (frames, singular tets).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "dualblock/core/vec3.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct GmshRunInfo {
  std::string version;
  int algorithm3d = 1;  // gmsh Mesh.Algorithm3D (1 Delaunay, 10 HXT)
  int threads = 1;      // gmsh General.NumThreads
  double size = 0;      // target element size used (0: the file's own mesh)
};

struct LoadInfo {
  std::string path;
  std::string format;             // "step", "geo", "msh", "vtk", "medit", ...
  std::size_t flipped_tets = 0;
  std::size_t unreferenced_vertices = 0;
  std::size_t ignored_cells = 0;  // non-tet cells skipped
  double load_seconds = 0;        // whole load, meshing included
  double read_seconds = 0;        // reading the file (gmsh's CAD import or a mesh reader)
  double mesh_seconds = 0;        // gmsh's tet meshing only (0 when the file holds a mesh)
  std::optional<GmshRunInfo> gmsh;
  std::vector<std::string> warnings;
};

struct Model {
  TetMesh mesh;
  GeometryModel geometry;
  // Per vertex: the X, Y, Z frame axes the file carried (not orthonormalised).
  std::optional<std::vector<std::array<Vec3, 3>>> frame_axes;
  // Per tet: the file's singular-tet flag (for comparison only).
  std::optional<std::vector<int>> sing_tet;
  LoadInfo info;
};

}  // namespace dualblock
