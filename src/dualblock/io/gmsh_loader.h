#pragma once
// CAD (.step .stp .igs .iges .brep .geo) and gmsh mesh (.msh v2, v4.1) loading through gmsh.
#include <filesystem>
#include <optional>

#include "dualblock/core/error.h"
#include "dualblock/core/log.h"
#include "dualblock/geometry/feature_tagging.h"
#include "dualblock/io/cad_defects.h"
#include "dualblock/io/model.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

// The most tets a load may ask gmsh for (`tets`, or a `size` that gives about as many): a mesh
// this big and its frame field fit in about 8 GB; more would mesh for hours.
inline constexpr std::size_t kMaxTets = 5'000'000;

enum class TetOptimiser { none, gmsh, extra };
const char* to_string(TetOptimiser optimiser);

struct GmshLoadOptions {
  // CAD only. Target tet count: the size is h = (4.7 V / N)^(1/3) for a part of volume V
  // (gmsh's Delaunay gives about 4.7 V / h^3 tets). Ignored when `size` is set.
  std::optional<std::size_t> target_tets;
  std::optional<double> size;              // target element size
  std::size_t default_target_tets = 50000;  // when neither is given
  int algorithm3d = 1;                      // pinned: meshes differ between algorithms
  int threads = 1;                          // pinned: HXT meshes depend on the thread count
  // Tet optimisation after meshing: gmsh's own (Mesh.Optimize) by default, then an extra pass
  // (gmsh's optimiser forced at a higher bar, Relocate3D: Debian's gmsh has no Netgen)
  // automatically when a flat tet survives it; `extra` runs that pass always; `none` neither.
  TetOptimiser optimise = TetOptimiser::gmsh;
  // CAD defects (coincident vertices, tiny curves and surfaces) are always looked for and reported;
  // with `heal` OCC's shape healing is tried on them (first in a child process: it can crash) and
  // kept when it leaves fewer defects and the same volume.
  bool heal = true;
  CadDefectOptions defects;
  FeatureTaggingOptions features;
  TetMeshBuildOptions mesh;
  // CAD only: where walls with fewer than 2 tets across cover over 1% of the boundary
  // (mesh/wall_thickness.h), the part is meshed again with a size of a third of their thickness
  // there (mesh/wall_size_field.h), unless that would add more than thin_wall_max_growth times the
  // tets asked for (then it warns). The tet count then exceeds the one asked for.
  bool refine_thin_walls = true;
  double thin_wall_max_growth = 4.0;
  // CAD only: gmsh's meshing runs in a child process (io/gmsh_generate_child.h), which reports
  // progress and stops at a cancel; off, it runs here (the same mesh, neither of those).
  bool mesh_in_child = true;
  // Discrete fallback for a .msh without boundary triangles.
  double feature_angle_deg = 30.0;
  // A .geo may run shell commands, read and write files: refused unless trusted (geo_safety.h).
  bool trust_geo = false;
  // An untrusted .geo still being parsed after this many seconds is stopped (0: no limit).
  double geo_time_limit_s = 60;
};

// Tet element size giving about `target_tets` tets for a part of volume `volume`.
double size_for_target_tets(double volume, std::size_t target_tets);

bool is_cad_extension(const std::filesystem::path& path);
bool is_gmsh_mesh_extension(const std::filesystem::path& path);

// Loads the file, meshes it (CAD), builds the TetMesh and classifies it on the gmsh entities.
// A CAD model keeps a projector onto its curves and surfaces (geometry.cad).
// Errors: missing file, gmsh failures (with gmsh's own message), no volume, no tets.
// Cost: gmsh's meshing plus O(#T log #T).
Expected<Model> load_with_gmsh(const std::filesystem::path& path, const GmshLoadOptions& options = {},
                               const Callbacks& callbacks = {});

}  // namespace dualblock
