#pragma once
// Model: a loaded part — its tet mesh, its geometry and classification, and what the file
// carried for later stages (frames, singular tets).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dualblock/core/vec3.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"
#include "dualblock/mesh/wall_thickness.h"

namespace dualblock {

struct GmshRunInfo {
  std::string version;
  int algorithm3d = 1;  // gmsh Mesh.Algorithm3D (1 Delaunay, 10 HXT)
  int threads = 1;      // gmsh General.NumThreads
  double size = 0;      // target element size used (0: the file's own mesh)
  std::string optimise = "none";  // "gmsh" (Mesh.Optimize), "extra" (and an extra pass), "none"
  bool extra = false;             // the extra pass ran (asked, or a flat tet survived gmsh's)
  double optimise_seconds = 0;    // of it the extra pass (gmsh's own is inside meshing)
  double thin_wall_size = 0;      // the smallest size of a second meshing for thin walls (0: none)
};

// A CAD defect found at load (io/cad_defects.h).
struct CadDefect {
  std::string kind;                // "coincident_vertices", "tiny_curve", "tiny_surface"
  int dim = 0;                     // of the entities: 0, 1 or 2
  std::vector<std::uint32_t> ids;  // dense entity ids of the model as read
  std::vector<int> tags;           // the CAD's own tags
  Vec3 at{};                       // where (midpoint, curve middle, surface centre)
  double size = 0;                 // distance, length or area
};

// What the load did about CAD defects.
struct CadHealInfo {
  bool tried = false;    // healing was tried (in a child process first: OCC's healing can crash)
  bool applied = false;  // and kept: it left fewer defects and the same volume
  std::size_t defects_after = 0;
  std::string message;   // why not, or what changed
};

// How thick the part is where it is thinnest (mesh/wall_thickness.h), measured on the mesh used.
struct WallInfo {
  std::optional<WallSample> thinnest;
  std::optional<WallSample> fewest_edges;
  double thin_area_fraction = 0;  // of the boundary, walls under 2 edge lengths thick
};
// Above this fraction of the boundary with walls under 2 edge lengths thick, the load warns (a
// wedge's tip alone stays below it).
inline constexpr double kThinWallWarnFraction = 0.01;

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
  // CAD only: defects of the model as read, their threshold, and the healing.
  std::vector<CadDefect> cad_defects;
  double cad_defect_threshold = 0;
  CadHealInfo cad_heal;
  // Tet shapes (mesh/tet_shape.h) of the mesh used: smallest, and slivers below 1e-3.
  double min_tet_shape = 1;
  std::size_t sliver_tets = 0;
  WallInfo walls;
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
