#include "dualblock/io/load_model.h"

#include <algorithm>
#include <chrono>

#include <fmt/format.h>

#include "dualblock/io/colors_to_labels.h"
#include "dualblock/geometry/feature_detection.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "dualblock/io/medit_reader.h"
#include "dualblock/io/text_scanner.h"
#include "dualblock/io/vtk_reader.h"
#include "dualblock/mesh/wall_thickness.h"

namespace dualblock {

namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// MEDIT: each boundary face takes the reference of its triangle.
Expected<std::vector<int>> labels_from_triangles(const std::string& file, const TetMesh& mesh, const RawTetMesh& raw) {
  struct Entry {
    std::array<std::uint32_t, 3> v;
    int ref;
    bool operator<(const Entry& o) const { return v < o.v; }
  };
  std::vector<Entry> entries;
  entries.reserve(raw.triangles.size());
  for (std::size_t i = 0; i < raw.triangles.size(); ++i) {
    auto v = raw.triangles[i];
    std::sort(v.begin(), v.end());
    entries.push_back({v, raw.triangle_refs[i]});
  }
  std::sort(entries.begin(), entries.end());
  std::vector<int> labels(mesh.num_boundary_faces(), 0);
  for (std::size_t f = 0; f < labels.size(); ++f) {
    const auto fv = mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)));
    Entry key{{fv[0].value, fv[1].value, fv[2].value}, 0};
    std::sort(key.v.begin(), key.v.end());
    auto it = std::lower_bound(entries.begin(), entries.end(), key);
    if (it == entries.end() || it->v != key.v)
      return input_error(fmt::format("{}: boundary face ({} {} {}) has no triangle in the Triangles section; "
                                     "give every boundary face a triangle or none",
                                     file, fv[0].value + 1, fv[1].value + 1, fv[2].value + 1));
    labels[f] = it->ref;
  }
  return labels;
}

Expected<Model> load_raw(const std::string& file, RawTetMesh raw, const LoadOptions& options, const std::string& format) {
  Model model;
  model.info.path = file;
  model.info.format = format;
  model.info.ignored_cells = raw.ignored_cells;
  const std::size_t num_points = raw.points.size();
  auto built = build_tet_mesh(std::move(raw.points), std::move(raw.tets), options.mesh);
  if (!built) return input_error(file + ": " + built.error().message);
  model.info.flipped_tets = built->flipped_tets;
  model.info.unreferenced_vertices = built->unreferenced_vertices;
  model.info.warnings = built->warnings;
  model.mesh = std::move(built->mesh);
  (void)num_points;

  TopologyOptions topo;
  topo.tagging = options.features;
  Expected<std::vector<int>> labels = std::vector<int>{};
  if (raw.colors) {
    topo.source = "colors";
    labels = face_labels_from_colors(model.mesh, *raw.colors);
  } else if (!raw.triangles.empty()) {
    topo.source = "references";
    labels = labels_from_triangles(file, model.mesh, raw);
  } else {
    topo.source = "features";
    labels = detect_surface_labels(model.mesh, FeatureDetectionOptions{options.feature_angle_deg});
  }
  if (!labels) return input_error(labels.error().message.rfind(file, 0) == 0 ? labels.error().message
                                                                             : file + ": " + labels.error().message);
  auto geometry = build_topology_from_face_labels(model.mesh, *labels, topo);
  if (!geometry) return input_error(file + ": " + geometry.error().message);
  model.geometry = std::move(*geometry);
  model.frame_axes = std::move(raw.frame_axes);
  model.sing_tet = std::move(raw.sing_tet);
  return model;
}

}  // namespace

namespace {

Expected<Model> read_model(const std::filesystem::path& path, const LoadOptions& options, const Callbacks& callbacks) {
  const auto start = std::chrono::steady_clock::now();
  const std::string file = path.string();
  const std::string ext = lower_extension(path);
  if (auto ok = check_input_file(path); !ok) return ok.error();

  if (is_cad_extension(path) || is_gmsh_mesh_extension(path)) return load_with_gmsh(path, options, callbacks);

  Expected<RawTetMesh> raw = input_error("");
  std::string format;
  if (ext == ".vtk") {
    raw = read_vtk(path);
    format = "vtk";
  } else if (ext == ".mesh") {
    raw = read_medit(path);
    format = "medit";
  } else {
    return input_error(fmt::format("{}: unknown model format '{}' (expected .step .stp .igs .iges .brep .geo .msh .vtk .mesh)",
                                   file, ext));
  }
  if (!raw) return raw.error();
  const double read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (options.target_tets || options.size)
    callbacks.message(LogLevel::warning, file + ": holds a mesh already; --tets and --size are ignored");
  auto model = load_raw(file, std::move(*raw), options, format);
  if (model) model->info.read_seconds = read_seconds;
  if (model) model->info.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return model;
}

// The walls with too few tets across: where no sheet fits between two surfaces.
void measure_walls(Model& model, const Callbacks& callbacks) {
  const WallThickness walls = measure_wall_thickness(model.mesh);
  WallInfo& info = model.info.walls;
  info.thinnest = walls.thinnest;
  info.fewest_edges = walls.fewest;
  info.thin_area_fraction = walls.thin_area_fraction;
  if (walls.fewest && walls.thin_area_fraction > kThinWallWarnFraction) {
    const WallSample& w = *walls.fewest;
    model.info.warnings.push_back(fmt::format(
        "walls under 2 edge lengths thick cover {:.1f}% of the boundary (e.g. {:.3g} thick, {:.2g} edges across, at "
        "({:.4g}, {:.4g}, {:.4g})): no sheet fits between their surfaces there; load with more tets or a size of at "
        "most {:.3g} (3 edges across)",
        100 * walls.thin_area_fraction, w.thickness, w.edges_across, w.at[0], w.at[1], w.at[2], w.thickness / 3));
    callbacks.message(LogLevel::warning, model.info.warnings.back());
  }
}

}  // namespace

Expected<Model> load_model(const std::filesystem::path& path, const LoadOptions& options, const Callbacks& callbacks) {
  auto model = read_model(path, options, callbacks);
  if (model) measure_walls(*model, callbacks);
  return model;
}

}  // namespace dualblock
