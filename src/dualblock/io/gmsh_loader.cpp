#include "dualblock/io/gmsh_loader.h"

#include <gmsh.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include "dualblock/geometry/feature_detection.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "dualblock/io/geo_safety.h"
#include "dualblock/io/gmsh_generate_child.h"
#include "dualblock/io/gmsh_session.h"
#include "dualblock/io/text_scanner.h"
#include "dualblock/mesh/tet_shape.h"
#include "dualblock/mesh/wall_size_field.h"
#include "dualblock/mesh/wall_thickness.h"

namespace dualblock {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// gmsh logs errors instead of throwing for some calls (open on a bad file): find them.
std::string first_error(const std::vector<std::string>& messages) {
  for (const auto& m : messages)
    if (m.rfind("Error", 0) == 0) return m;
  return {};
}

// Projection onto the CAD entities of one gmsh model; keeps the gmsh session alive.
class GmshCadProjector final : public CadProjector {
 public:
  GmshCadProjector(std::shared_ptr<GmshSession> session, std::string model, std::vector<int> curve_tags,
                   std::vector<int> surface_tags)
      : session_(std::move(session)),
        model_(std::move(model)),
        curve_tags_(std::move(curve_tags)),
        surface_tags_(std::move(surface_tags)) {}

  ~GmshCadProjector() override {
    std::lock_guard lock(session_->mutex());
    try {
      gmsh::model::setCurrent(model_);
      gmsh::model::remove();
    } catch (...) {
    }
  }

  Vec3 project_on_curve(CurveId curve, const Vec3& p) const override { return project(1, curve_tags_[curve.index()], p); }

  std::vector<Vec3> curve_points(CurveId curve, int n) const override {
    std::lock_guard lock(session_->mutex());
    try {
      gmsh::model::setCurrent(model_);
      const std::vector<double> params = curve_params(curve_tags_[curve.index()], n);
      std::vector<double> xyz;
      gmsh::model::getValue(1, curve_tags_[curve.index()], params, xyz);
      if (params.empty() || xyz.size() != 3 * params.size()) return {};
      std::vector<Vec3> out(params.size());
      for (std::size_t i = 0; i < out.size(); ++i) out[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
      return out;
    } catch (...) {
      return {};
    }
  }

  // The curve's parameters mapped onto the surface through its p-curve (exact, and cheaper than a
  // closest-point search); the closest point where gmsh has no p-curve.
  std::vector<Vec3> surface_normals_along(CurveId curve, SurfaceId surface, int n) const override {
    std::lock_guard lock(session_->mutex());
    try {
      gmsh::model::setCurrent(model_);
      const int ctag = curve_tags_[curve.index()], stag = surface_tags_[surface.index()];
      const std::vector<double> params = curve_params(ctag, n);
      if (params.empty()) return {};
      std::vector<double> uv;
      try {
        gmsh::model::reparametrizeOnSurface(1, ctag, params, stag, uv);
      } catch (...) {
        uv.clear();
      }
      if (uv.size() != 2 * params.size()) {
        std::vector<double> xyz, closest, ignored;
        gmsh::model::getValue(1, ctag, params, xyz);
        gmsh::model::getClosestPoint(2, stag, xyz, closest, ignored);
        gmsh::model::getParametrization(2, stag, closest, uv);
      }
      if (uv.size() != 2 * params.size()) return {};
      std::vector<double> normals;
      gmsh::model::getNormal(stag, uv, normals);
      if (normals.size() != 3 * params.size()) return {};
      std::vector<Vec3> out(params.size());
      for (std::size_t i = 0; i < out.size(); ++i) out[i] = unit_or_zero({normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]});
      return out;
    } catch (...) {
      return {};
    }
  }

  Vec3 surface_normal(SurfaceId surface, const Vec3& p) const override {
    std::lock_guard lock(session_->mutex());
    try {
      gmsh::model::setCurrent(model_);
      // gmsh 4.8's getClosestPoint returns no usable surface parameters: ask getParametrization.
      std::vector<double> closest, uv, normal;
      gmsh::model::getClosestPoint(2, surface_tags_[surface.index()], {p[0], p[1], p[2]}, closest, uv);
      if (closest.size() != 3) return {0, 0, 0};
      gmsh::model::getParametrization(2, surface_tags_[surface.index()], closest, uv);
      if (uv.size() != 2) return {0, 0, 0};
      gmsh::model::getNormal(surface_tags_[surface.index()], uv, normal);
      if (normal.size() != 3) return {0, 0, 0};
      return unit_or_zero({normal[0], normal[1], normal[2]});
    } catch (...) {
      return {0, 0, 0};
    }
  }
  Vec3 project_on_surface(SurfaceId surface, const Vec3& p) const override {
    return project(2, surface_tags_[surface.index()], p);
  }

 private:
  // On a gmsh failure the point is returned unchanged (the caller measures the distance).
  Vec3 project(int dim, int tag, const Vec3& p) const {
    std::lock_guard lock(session_->mutex());
    try {
      gmsh::model::setCurrent(model_);
      std::vector<double> closest, param;
      gmsh::model::getClosestPoint(dim, tag, {p[0], p[1], p[2]}, closest, param);
      if (closest.size() == 3) return {closest[0], closest[1], closest[2]};
    } catch (...) {
    }
    return p;
  }

  static Vec3 unit_or_zero(const Vec3& v) {
    const double l = norm(v);
    return l > 1e-12 && std::isfinite(l) ? (1.0 / l) * v : Vec3{0, 0, 0};
  }

  static std::vector<double> curve_params(int tag, int n) {
    std::vector<double> lo, hi;
    gmsh::model::getParametrizationBounds(1, tag, lo, hi);
    if (lo.size() != 1 || hi.size() != 1 || n <= 0) return {};
    std::vector<double> params(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) params[i] = lo[0] + (hi[0] - lo[0]) * (i + 0.5) / n;
    return params;
  }

  std::shared_ptr<GmshSession> session_;
  std::string model_;
  std::vector<int> curve_tags_;
  std::vector<int> surface_tags_;
};

struct Triangle {
  std::array<std::uint32_t, 3> v;  // sorted
  std::uint32_t surface;
  friend bool operator<(const Triangle& a, const Triangle& b) { return a.v < b.v; }
};

std::array<std::uint32_t, 3> sorted3(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  std::array<std::uint32_t, 3> v{a, b, c};
  std::sort(v.begin(), v.end());
  return v;
}

template <class T>
std::vector<T> dedup_sorted(std::vector<T> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

struct Extracted {
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 4>> tets;
  std::vector<std::size_t> node_index;  // gmsh node tag -> vertex index (or npos)
  std::vector<std::size_t> node_tag;    // vertex index -> gmsh node tag
};

constexpr std::size_t kNoIndex = static_cast<std::size_t>(-1);

// All nodes (ordered by tag, for determinism) and all linear tets of the current model.
Expected<Extracted> extract_mesh(const std::string& file) {
  Extracted out;
  std::vector<std::size_t> tags;
  std::vector<double> coords, param;
  gmsh::model::mesh::getNodes(tags, coords, param, -1, -1, false, false);
  if (tags.empty()) return input_error(file + ": the model has no mesh nodes");
  std::size_t max_tag = *std::max_element(tags.begin(), tags.end());
  std::vector<std::size_t> slot(max_tag + 1, kNoIndex);
  for (std::size_t i = 0; i < tags.size(); ++i) slot[tags[i]] = i;
  out.node_index.assign(max_tag + 1, kNoIndex);
  out.points.reserve(tags.size());
  for (std::size_t tag = 0; tag <= max_tag; ++tag) {
    if (slot[tag] == kNoIndex) continue;
    const std::size_t i = slot[tag];
    out.node_index[tag] = out.points.size();
    out.node_tag.push_back(tag);
    out.points.push_back({coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]});
  }
  std::vector<std::size_t> element_tags, node_tags;
  gmsh::model::mesh::getElementsByType(4, element_tags, node_tags);
  if (element_tags.empty()) return input_error(file + ": the model has no linear tetrahedra");
  out.tets.resize(element_tags.size());
  for (std::size_t e = 0; e < element_tags.size(); ++e)
    for (int k = 0; k < 4; ++k) {
      const std::size_t tag = node_tags[4 * e + k];
      if (tag > max_tag || out.node_index[tag] == kNoIndex)
        return input_error(fmt::format("{}: tetrahedron {} uses unknown node {}", file, element_tags[e], tag));
      out.tets[e][k] = static_cast<std::uint32_t>(out.node_index[tag]);
    }
  return out;
}

std::vector<int> entity_tags(int dim) {
  gmsh::vectorpair dim_tags;
  gmsh::model::getEntities(dim_tags, dim);
  std::vector<int> tags;
  for (const auto& [d, t] : dim_tags) tags.push_back(t);
  std::sort(tags.begin(), tags.end());
  return tags;
}

template <class IdT>
void add_unique(std::vector<IdT>& list, IdT id) {
  if (std::find(list.begin(), list.end(), id) == list.end()) list.push_back(id);
}

void complete_adjacency_from_mesh(const TetMesh& mesh, GeometryModel& geo) {
  for (std::size_t c = 0; c < geo.curves.size(); ++c) {
    GeomCurve& curve = geo.curves[c];
    if (!curve.vertices.empty()) continue;
    for (const auto& seg : curve.segments)
      for (VertexId v : seg) {
        const Classification& cl = geo.vertex_classification[v.index()];
        if (cl.dim != 0) continue;
        add_unique(curve.vertices, GeomVertexId(cl.id));
        add_unique(geo.vertices[cl.id].curves, CurveId(static_cast<std::uint32_t>(c)));
      }
  }
  // Curve -> surfaces through the boundary faces holding its segments.
  std::vector<std::vector<SurfaceId>> curve_surfaces(geo.curves.size());
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> segment_curve;
  for (std::size_t c = 0; c < geo.curves.size(); ++c)
    for (const auto& seg : geo.curves[c].segments)
      segment_curve[{std::min(seg[0].value, seg[1].value), std::max(seg[0].value, seg[1].value)}] = static_cast<std::uint32_t>(c);
  if (!segment_curve.empty())
    for (std::size_t f = 0; f < mesh.num_boundary_faces(); ++f) {
      const SurfaceId s = geo.face_surface[f];
      if (!s.valid()) continue;
      const auto fv = mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)));
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = fv[k].value, b = fv[(k + 1) % 3].value;
        auto it = segment_curve.find({std::min(a, b), std::max(a, b)});
        if (it != segment_curve.end()) add_unique(curve_surfaces[it->second], s);
      }
    }
  for (std::size_t c = 0; c < geo.curves.size(); ++c) {
    if (!geo.curves[c].surfaces.empty()) continue;
    for (SurfaceId s : curve_surfaces[c]) {
      geo.curves[c].surfaces.push_back(s);
      add_unique(geo.surfaces[s.index()].curves, CurveId(static_cast<std::uint32_t>(c)));
    }
  }
  for (std::size_t v = 0; v < geo.volumes.size(); ++v) {
    if (!geo.volumes[v].surfaces.empty() || geo.volumes.size() != 1) continue;
    for (std::size_t s = 0; s < geo.surfaces.size(); ++s)
      if (!geo.surfaces[s].faces.empty()) {
        geo.volumes[v].surfaces.push_back(SurfaceId(static_cast<std::uint32_t>(s)));
        add_unique(geo.surfaces[s].volumes, VolumeId(static_cast<std::uint32_t>(v)));
      }
  }
}

// Geometry from the gmsh entities: topology through getAdjacencies, classification through the
// per-entity getNodes loop, boundary faces matched to the surfaces' triangles.
Expected<GeometryModel> classify_on_entities(const std::string& file, const TetMesh& mesh, const Extracted& ex,
                                             const GmshLoadOptions& options) {
  GeometryModel geo;
  const std::array<std::vector<int>, 4> tags = {entity_tags(0), entity_tags(1), entity_tags(2), entity_tags(3)};
  std::array<std::map<int, std::uint32_t>, 4> index_of;
  for (int d = 0; d < 4; ++d)
    for (std::size_t i = 0; i < tags[d].size(); ++i) index_of[d][tags[d][i]] = static_cast<std::uint32_t>(i);

  geo.vertices.resize(tags[0].size());
  geo.curves.resize(tags[1].size());
  geo.surfaces.resize(tags[2].size());
  geo.volumes.resize(tags[3].size());
  for (std::size_t i = 0; i < tags[0].size(); ++i) geo.vertices[i].source_tag = tags[0][i];
  for (std::size_t i = 0; i < tags[1].size(); ++i) geo.curves[i].source_tag = tags[1][i];
  for (std::size_t i = 0; i < tags[2].size(); ++i) geo.surfaces[i].source_tag = tags[2][i];
  for (std::size_t i = 0; i < tags[3].size(); ++i) geo.volumes[i].source_tag = tags[3][i];

  // Topology: downward adjacency of each entity.
  for (int d = 1; d < 4; ++d)
    for (std::size_t i = 0; i < tags[d].size(); ++i) {
      std::vector<int> up, down;
      gmsh::model::getAdjacencies(d, tags[d][i], up, down);
      for (int t : dedup_sorted(down)) {
        auto it = index_of[d - 1].find(std::abs(t));
        if (it == index_of[d - 1].end()) continue;
        const std::uint32_t lower = it->second, self = static_cast<std::uint32_t>(i);
        if (d == 1) {
          geo.curves[self].vertices.push_back(GeomVertexId(lower));
          geo.vertices[lower].curves.push_back(CurveId(self));
        } else if (d == 2) {
          geo.surfaces[self].curves.push_back(CurveId(lower));
          geo.curves[lower].surfaces.push_back(SurfaceId(self));
        } else {
          geo.volumes[self].surfaces.push_back(SurfaceId(lower));
          geo.surfaces[lower].volumes.push_back(VolumeId(self));
        }
      }
    }

  // Classification: each node on the entity gmsh classified it on (includeBoundary = false).
  const std::size_t nv = mesh.num_vertices();
  geo.vertex_classification.assign(nv, Classification{3, 0});
  std::vector<std::uint8_t> seen(nv, 0);
  for (int d = 0; d < 4; ++d)
    for (std::size_t i = 0; i < tags[d].size(); ++i) {
      std::vector<std::size_t> node_tags;
      std::vector<double> coords, param;
      gmsh::model::mesh::getNodes(node_tags, coords, param, d, tags[d][i], false, false);
      for (std::size_t k = 0; k < node_tags.size(); ++k) {
        const std::size_t tag = node_tags[k];
        if (tag >= ex.node_index.size() || ex.node_index[tag] == kNoIndex) continue;
        const std::size_t v = ex.node_index[tag];
        if (seen[v]) continue;  // entities are visited by increasing dimension: lowest wins
        seen[v] = 1;
        geo.vertex_classification[v] = Classification{static_cast<std::uint8_t>(d), static_cast<std::uint32_t>(i)};
        if (d == 0) geo.vertices[i].position = ex.points[v];
      }
    }
  // A vertex of a geometric point with no mesh node (rare): place it on the CAD point.
  for (std::size_t i = 0; i < tags[0].size(); ++i) {
    std::vector<double> value;
    try {
      gmsh::model::getValue(0, tags[0][i], {}, value);
      if (value.size() == 3) geo.vertices[i].position = {value[0], value[1], value[2]};
    } catch (...) {
    }
  }

  // Curve segments.
  for (std::size_t i = 0; i < tags[1].size(); ++i) {
    std::vector<std::size_t> element_tags, node_tags;
    gmsh::model::mesh::getElementsByType(1, element_tags, node_tags, tags[1][i]);
    for (std::size_t e = 0; e < element_tags.size(); ++e) {
      const std::size_t a = node_tags[2 * e], b = node_tags[2 * e + 1];
      if (a >= ex.node_index.size() || b >= ex.node_index.size() || ex.node_index[a] == kNoIndex ||
          ex.node_index[b] == kNoIndex)
        return input_error(fmt::format("{}: line element {} on curve {} uses an unknown node", file, element_tags[e], tags[1][i]));
      geo.curves[i].segments.push_back({VertexId(static_cast<std::uint32_t>(ex.node_index[a])),
                                        VertexId(static_cast<std::uint32_t>(ex.node_index[b]))});
    }
  }

  // Boundary faces onto the surfaces' triangles.
  std::vector<Triangle> triangles;
  for (std::size_t i = 0; i < tags[2].size(); ++i) {
    std::vector<std::size_t> element_tags, node_tags;
    gmsh::model::mesh::getElementsByType(2, element_tags, node_tags, tags[2][i]);
    for (std::size_t e = 0; e < element_tags.size(); ++e) {
      std::array<std::uint32_t, 3> v{};
      for (int k = 0; k < 3; ++k) {
        const std::size_t tag = node_tags[3 * e + k];
        if (tag >= ex.node_index.size() || ex.node_index[tag] == kNoIndex)
          return input_error(fmt::format("{}: triangle {} on surface {} uses an unknown node", file, element_tags[e], tags[2][i]));
        v[k] = static_cast<std::uint32_t>(ex.node_index[tag]);
      }
      triangles.push_back({sorted3(v[0], v[1], v[2]), static_cast<std::uint32_t>(i)});
    }
  }
  std::sort(triangles.begin(), triangles.end());
  geo.face_surface.assign(mesh.num_boundary_faces(), SurfaceId());
  std::size_t unmatched = 0;
  BoundaryFaceId first_unmatched;
  for (std::size_t f = 0; f < mesh.num_boundary_faces(); ++f) {
    const auto fv = mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)));
    const Triangle key{sorted3(fv[0].value, fv[1].value, fv[2].value), 0};
    auto it = std::lower_bound(triangles.begin(), triangles.end(), key);
    if (it == triangles.end() || it->v != key.v) {
      if (unmatched++ == 0) first_unmatched = BoundaryFaceId(static_cast<std::uint32_t>(f));
      continue;
    }
    geo.face_surface[f] = SurfaceId(it->surface);
    geo.surfaces[it->surface].faces.push_back(BoundaryFaceId(static_cast<std::uint32_t>(f)));
  }
  if (unmatched > 0) {
    const auto fv = mesh.boundary_face_vertices(first_unmatched);
    return input_error(fmt::format("{}: {} boundary faces of the tet mesh lie on no surface (first: face {} with vertices {} {} {})",
                                   file, unmatched, first_unmatched.value, fv[0].value, fv[1].value, fv[2].value));
  }

  // .msh v2 stores no topology: where gmsh gave an entity no downward adjacency, take it from the mesh.
  complete_adjacency_from_mesh(mesh, geo);

  // Nodes gmsh put on internal surfaces or curves (assemblies) are inside the mesh: interior.
  std::size_t demoted = 0;
  for (std::size_t v = 0; v < nv; ++v)
    if (geo.vertex_classification[v].dim < 3 && !mesh.is_boundary_vertex(VertexId(static_cast<std::uint32_t>(v)))) {
      geo.vertex_classification[v] = Classification{3, 0};
      ++demoted;
    }
  (void)demoted;
  // CAD: tagged once the projector exists (exact angles from the CAD surfaces), after the lock.
  if (!is_cad_extension(file)) tag_features(mesh, geo, options.features);
  return geo;
}

double cad_volume(const std::vector<int>& volume_tags) {
  double total = 0;
  for (int tag : volume_tags) {
    double mass = 0;
    gmsh::model::occ::getMass(3, tag, mass);
    total += std::abs(mass);
  }
  return total;
}

// The CAD surfaces' area (OCC only; 0 when the kernel cannot say).
double cad_surface_area() {
  double total = 0;
  try {
    gmsh::vectorpair surfaces;
    gmsh::model::getEntities(surfaces, 2);
    for (const auto& [dim, tag] : surfaces) {
      double mass = 0;
      gmsh::model::occ::getMass(dim, tag, mass);
      total += std::abs(mass);
    }
  } catch (...) {
    return 0;
  }
  return total;
}

// Surface triangles of size h on `area` (equilateral: sqrt(3)/4 h^2 each).
double expected_surface_triangles(double area, double size) { return area / (0.433 * size * size); }

void set_meshing_options(const GmshLoadOptions& options, double size) {
  gmsh::option::setNumber("Mesh.Algorithm", 6);  // Frontal-Delaunay surfaces
  gmsh::option::setNumber("Mesh.Algorithm3D", options.algorithm3d);
  gmsh::option::setNumber("General.NumThreads", options.threads);
  // 0 would mean "General.NumThreads" in gmsh 4.8, but say it: HXT's meshes depend on the count.
  gmsh::option::setNumber("Mesh.MaxNumThreads1D", options.threads);
  gmsh::option::setNumber("Mesh.MaxNumThreads2D", options.threads);
  gmsh::option::setNumber("Mesh.MaxNumThreads3D", options.threads);
  gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
  gmsh::option::setNumber("Mesh.MeshSizeMin", size);
  gmsh::option::setNumber("Mesh.MeshSizeMax", size);
  gmsh::option::setNumber("Mesh.ElementOrder", 1);
  gmsh::option::setNumber("Mesh.RandomSeed", 1);
  gmsh::option::setNumber("Mesh.Optimize", options.optimise == TetOptimiser::none ? 0 : 1);
  gmsh::option::setNumber("Mesh.OptimizeThreshold", 0.3);
}


// gmsh's generate(3) on the current model, in a child process unless options.mesh_in_child is
// off; "" or what failed, in gmsh's words (its messages are dropped, as they always were: only an
// error counts). A cancel (a progress callback that throws) goes through.
std::string generate_3d(const GmshLoadOptions& options, double expected_tets, const std::string& step,
                        const Callbacks& callbacks, GmshSession& session) {
  if (!options.mesh_in_child) {
    callbacks.report_progress(step, 0.0);
    gmsh::model::mesh::generate(3);
    callbacks.report_progress(step, 1.0);
    const std::string err = first_error(session.take_messages());
    return err.empty() ? err : "gmsh meshing failed: " + err;
  }
  session.take_messages();
  auto meshed = generate_mesh_in_child({step, expected_tets}, callbacks);
  if (!meshed) return meshed.error().message;
  const std::string err = first_error(meshed->messages);
  return err.empty() ? err : "gmsh meshing failed: " + err;
}

// Meshes the part again, in the current gmsh model, when walls under 2 edge lengths thick cover
// over kThinWallWarnFraction of its boundary: a third of their thickness across them, graded to
// `size` away from them. Not when the estimate of the tets it adds is over thin_wall_max_growth
// times the mesh's: then only a message.
struct ThinWallRemesh {
  bool remeshed = false;
  double smallest_size = 0;
  std::string message;
};

ThinWallRemesh remesh_thin_walls(const TetMesh& mesh, double size, const GmshLoadOptions& options, const Callbacks& callbacks,
                                 GmshSession& session) {
  ThinWallRemesh out;
  const WallThickness walls = measure_wall_thickness(mesh);
  if (!walls.fewest || !(walls.thin_area_fraction > kThinWallWarnFraction)) return out;
  const WallSizeField field = thin_wall_size_field(mesh, walls, WallThicknessOptions{}.thin_edges_across, size);
  if (field.empty()) return out;
  const double tets = static_cast<double>(mesh.num_tets());
  if (field.estimated_extra_tets() > options.thin_wall_max_growth * tets) {
    out.message = fmt::format(
        "walls under 2 edge lengths thick cover {:.1f}% of the boundary; meshing them 3 edges across would add "
        "about {:.3g} tets to {:.0f}, so they are kept as they are (give a size of at most {:.3g} to mesh them)",
        100 * walls.thin_area_fraction, field.estimated_extra_tets(), tets, field.smallest());
    return out;
  }
  gmsh::model::mesh::clear();
  gmsh::option::setNumber("Mesh.MeshSizeMin", field.smallest());
  gmsh::model::mesh::setSizeCallback([&field](int, int, double x, double y, double z) { return field.size_at({x, y, z}); });
  std::string err;
  try {
    err = generate_3d(options, tets + field.estimated_extra_tets(), "mesh thin walls", callbacks, session);
  } catch (...) {
    gmsh::model::mesh::setSizeCallback(nullptr);
    gmsh::option::setNumber("Mesh.MeshSizeMin", size);
    throw;
  }
  gmsh::model::mesh::setSizeCallback(nullptr);
  gmsh::option::setNumber("Mesh.MeshSizeMin", size);
  if (!err.empty()) throw std::runtime_error(err);
  out.remeshed = true;
  out.smallest_size = field.smallest();
  out.message = fmt::format(
      "walls under 2 edge lengths thick covered {:.1f}% of the boundary ({:.3g} thick, {:.2g} edges across, at ({:.4g}, "
      "{:.4g}, {:.4g})): meshed again with size {:.3g} across them (mesh.walls has the result)",
      100 * walls.thin_area_fraction, walls.fewest->thickness, walls.fewest->edges_across, walls.fewest->at[0],
      walls.fewest->at[1], walls.fewest->at[2], field.smallest());
  return out;
}

// Where a flat tet lies in the CAD: the entities its nodes are on, by dense id and tag.
std::string flat_tet_entities(const Extracted& ex, const std::array<std::uint32_t, 4>& tet) {
  static const char* names[] = {"vertex", "curve", "surface", "volume"};
  // The entity each node is on: the lowest dimension holding it (an error path: one pass is fine).
  std::array<std::pair<int, int>, 4> on;
  on.fill({3, -1});
  for (int dim = 0; dim < 3; ++dim)
    for (int tag : entity_tags(dim)) {
      std::vector<std::size_t> node_tags;
      std::vector<double> coords, param;
      gmsh::model::mesh::getNodes(node_tags, coords, param, dim, tag, false, false);
      for (std::size_t n : node_tags)
        for (int k = 0; k < 4; ++k)
          if (on[k].second < 0 && n == ex.node_tag[tet[k]]) on[k] = {dim, tag};
    }
  std::vector<std::pair<int, int>> seen;
  std::string out;
  for (const auto& [dim, tag] : on) {
    if (std::find(seen.begin(), seen.end(), std::pair{dim, tag}) != seen.end()) continue;
    seen.push_back({dim, tag});
    if (tag < 0) {
      out += fmt::format("{}the volume", out.empty() ? "" : ", ");
      continue;
    }
    const std::vector<int> tags = entity_tags(dim);
    const auto it = std::lower_bound(tags.begin(), tags.end(), tag);
    const std::size_t id = it != tags.end() && *it == tag ? static_cast<std::size_t>(it - tags.begin()) : 0;
    out += fmt::format("{}{} {} (CAD tag {})", out.empty() ? "" : ", ", names[dim], id, tag);
  }
  return out.empty() ? "no CAD entity found" : out;
}

// The error for flat tets that survived optimisation: where, on which entities, the CAD defects
// nearest to them, and what to try.
std::string describe_flat_tets(const Extracted& ex, const TetShapeSummary& shapes, const std::vector<CadDefect>& defects,
                               double size, bool extra) {
  const std::size_t worst = shapes.min_shape_tet;
  const auto& tet = ex.tets[worst];
  Vec3 c{0, 0, 0};
  for (std::uint32_t v : tet) c = c + 0.25 * ex.points[v];
  std::string text = fmt::format(
      "{} tet{} of gmsh's mesh {} flat (volume zero relative to the edges) after {}optimisation; the flattest, tet {} "
      "(shape {:.3g}), at ({:.6g}, {:.6g}, {:.6g}) has its nodes on {}",
      shapes.flat_count, shapes.flat_count == 1 ? "" : "s", shapes.flat_count == 1 ? "is" : "are", extra ? "gmsh's and the extra " : "gmsh's ",
      worst, shapes.min_shape, c[0], c[1], c[2], flat_tet_entities(ex, tet));
  std::vector<const CadDefect*> near;
  for (const CadDefect& d : defects)
    if (norm(d.at - c) <= 5 * size) near.push_back(&d);
  std::sort(near.begin(), near.end(), [&](const CadDefect* a, const CadDefect* b) { return norm(a->at - c) < norm(b->at - c); });
  if (!near.empty()) {
    text += "; CAD defects there: ";
    for (std::size_t i = 0; i < near.size() && i < 3; ++i) text += (i ? "; " : "") + describe_cad_defect(*near[i]);
  } else if (!defects.empty()) {
    text += fmt::format("; the CAD has {} defect{} elsewhere (dualblock info lists them)", defects.size(), defects.size() == 1 ? "" : "s");
  }
  text += extra ? "; try another size (10% more or fewer tets), or repair the CAD there"
                : "; try another size (10% more or fewer tets), --optimise extra, or repair the CAD there";
  return text;
}

// Debian's gmsh 4.8.4 has no Netgen: the extra pass is gmsh's own optimiser forced for more
// passes at a higher quality bar, then node relocation.
void extra_optimisation() {
  gmsh::option::setNumber("Mesh.OptimizeThreshold", 0.5);
  gmsh::model::mesh::optimize("", true, 4);
  gmsh::model::mesh::optimize("Relocate3D", true, 4);
  gmsh::option::setNumber("Mesh.OptimizeThreshold", 0.3);
}

// Runs OCC's healing once in a child process (it can crash in 4.8) and reports how many defects
// it leaves, or -1 when it failed, crashed, changed the volume or ran past the time limit.
// OCC's healing steps, as gmsh's healShapes takes them. Measured on gmsh 4.8.4: sewing and
// making solids lose the solid of a sound part; fixing small edges alone adds vertices.
struct HealSteps {
  bool degenerated, small_edges, small_faces;
};
constexpr std::array<HealSteps, 2> kHealCandidates = {{{false, false, true}, {true, true, true}}};

void heal_shapes(double tolerance, const HealSteps& steps) {
  gmsh::vectorpair out;
  gmsh::model::occ::healShapes(out, {}, tolerance, steps.degenerated, steps.small_edges, steps.small_faces, false, false);
  gmsh::model::occ::synchronize();
}

// The trial also meshes the healed surfaces: a healed face gmsh cannot mesh throws inside an
// OpenMP region, which ends the process.
int trial_heal(double tolerance, const HealSteps& steps, double volume_before, const GmshLoadOptions& options, double size,
               double seconds) {
  const pid_t child = ::fork();
  if (child < 0) return -1;
  if (child == 0) {
    int code = 255;
    try {
      heal_shapes(tolerance, steps);
      const std::vector<int> volumes = entity_tags(3);
      double volume = 0;
      for (int t : volumes) {
        double m = 0;
        gmsh::model::occ::getMass(3, t, m);
        volume += std::abs(m);
      }
      if (!volumes.empty() && std::abs(volume - volume_before) <= 0.01 * volume_before) {
        const CadDefectScan after = find_cad_defects(options.defects);
        set_meshing_options(options, size);
        gmsh::model::mesh::generate(2);
        code = static_cast<int>(std::min<std::size_t>(after.coincident_vertices + after.tiny_curves + after.tiny_surfaces, 250));
      }
    } catch (...) {
    }
    ::_exit(code);
  }
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(child, &status, WNOHANG);
    if (done == child) break;
    if (done < 0 && errno != EINTR) return -1;
    if (Clock::now() >= deadline) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) == 255) return -1;
  return WEXITSTATUS(status);
}

bool is_occ_model() {
  gmsh::vectorpair dim_tags;
  try {
    gmsh::model::occ::getEntities(dim_tags, 3);
  } catch (...) {
    return false;
  }
  return !dim_tags.empty();
}

// Finds the CAD defects and, when asked and the model is OCC's, heals them where a trial shows
// that healing works. Fills info.cad_*.
void scan_and_heal(const GmshLoadOptions& options, double size, GmshSession& session, LoadInfo& info) {
  CadDefectScan scan = find_cad_defects(options.defects);
  session.take_messages();  // the scan's OCC queries log errors on a built-in kernel model: not the user's
  info.cad_defects = scan.defects;
  info.cad_defect_threshold = scan.threshold;
  const std::size_t before = scan.coincident_vertices + scan.tiny_curves + scan.tiny_surfaces;
  info.cad_heal.defects_after = before;
  if (before == 0 || !options.heal) return;
  if (!is_occ_model()) {
    info.cad_heal.message = "not healed: the model is not OpenCASCADE's (a .geo without SetFactory(\"OpenCASCADE\"))";
    session.take_messages();
    return;
  }
  const std::vector<int> volumes = entity_tags(3);
  const double volume = cad_volume(volumes);
  info.cad_heal.tried = true;
  const HealSteps* chosen = nullptr;
  int best = -1;
  for (const HealSteps& steps : kHealCandidates) {
    const int trial = trial_heal(scan.threshold, steps, volume, options, size, 60);
    if (trial >= 0 && static_cast<std::size_t>(trial) < before) {
      chosen = &steps;
      break;
    }
    best = std::max(best, trial);
  }
  if (!chosen) {
    info.cad_heal.message = best < 0 ? "not healed: OCC's healing failed, crashed or changed the volume in a trial"
                                     : "not healed: OCC's healing left as many defects";
    session.take_messages();
    return;
  }
  heal_shapes(scan.threshold, *chosen);
  const CadDefectScan after = find_cad_defects(options.defects);
  info.cad_heal.applied = true;
  info.cad_heal.defects_after = after.coincident_vertices + after.tiny_curves + after.tiny_surfaces;
  info.cad_heal.message = fmt::format("healed with OCC (tolerance {:.3g}): {} defects left of {}", scan.threshold,
                                      info.cad_heal.defects_after, before);
  session.take_messages();
}

}  // namespace

const char* to_string(TetOptimiser optimiser) {
  switch (optimiser) {
    case TetOptimiser::none: return "none";
    case TetOptimiser::gmsh: return "gmsh";
    case TetOptimiser::extra: return "extra";
  }
  return "gmsh";
}

double size_for_target_tets(double volume, std::size_t target_tets) {
  return std::cbrt(4.7 * volume / static_cast<double>(std::max<std::size_t>(target_tets, 1)));
}

bool is_cad_extension(const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  return ext == ".step" || ext == ".stp" || ext == ".igs" || ext == ".iges" || ext == ".brep" || ext == ".geo";
}

bool is_gmsh_mesh_extension(const std::filesystem::path& path) { return lower_extension(path) == ".msh"; }

Expected<Model> load_with_gmsh(const std::filesystem::path& path, const GmshLoadOptions& options,
                               const Callbacks& callbacks) {
  const auto start = Clock::now();
  const std::string file = path.string();
  if (auto ok = check_input_file(path); !ok) return ok.error();
  if (options.size && !(*options.size > 0 && std::isfinite(*options.size)))
    return input_error(fmt::format("{}: the element size must be positive, got {}", file, *options.size));
  if (options.target_tets && *options.target_tets == 0) return input_error(file + ": the target tet count must be positive");
  if (options.target_tets && *options.target_tets > kMaxTets)
    return input_error(fmt::format("{}: {} tets is over the limit of {} tets", file, *options.target_tets, kMaxTets));
  const std::string extension = lower_extension(path);
  if (extension == ".geo" && !options.trust_geo)
    if (auto ok = check_geo_script(path); !ok) return ok.error();
  if (extension == ".msh")
    if (auto ok = check_msh_header(path); !ok) return ok.error();

  const bool cad = is_cad_extension(path);
  auto session = GmshSession::acquire();
  std::unique_lock lock(session->mutex());
  const std::string model_name = session->new_model_name();
  session->take_messages();

  Model model;
  model.info.path = file;
  model.info.format = lower_extension(path).substr(1);
  bool keep_gmsh_model = false;
  std::vector<int> curve_tags, surface_tags;

  auto fail = [&](const std::string& what) -> Error {
    const std::string logged = first_error(session->take_messages());
    try {
      gmsh::model::setCurrent(model_name);
      gmsh::model::remove();
    } catch (...) {
    }
    std::string message = file + ": " + what;
    if (!logged.empty() && what.find(logged) == std::string::npos) message += " (gmsh: " + logged + ")";
    return input_error(message);
  };

  try {
    GmshRunInfo run;
    gmsh::option::getString("General.Version", run.version);
    gmsh::model::add(model_name);
    const std::string ext = lower_extension(path);
    const auto read_start = Clock::now();
    if (cad && ext != ".geo") {
      gmsh::vectorpair imported;
      gmsh::model::occ::importShapes(file, imported, /*highestDimOnly=*/true);
      gmsh::model::occ::synchronize();
    } else {
      // A script that never ends, or a .msh that crashes gmsh, stops in a child process, not here.
      if (((ext == ".geo" && !options.trust_geo) || ext == ".msh") && options.geo_time_limit_s > 0)
        if (auto ok = dry_run_geo(path, options.geo_time_limit_s, callbacks); !ok)
          return fail(ok.error().message.substr(file.size() + 2));
      // merge, not open: open would clear the other models (kept for CAD projection).
      gmsh::merge(file);
    }
    model.info.read_seconds = seconds_since(read_start);
    if (auto err = first_error(session->take_messages()); !err.empty()) return fail("gmsh cannot read it: " + err);

    const std::vector<int> volumes = entity_tags(3);
    if (volumes.empty()) return fail("the file holds no volume");

    if (cad) {
      double size = 0, part_volume = 0;
      {
        double volume = 0;
        try {
          volume = cad_volume(volumes);
        } catch (...) {
          volume = 0;
        }
        if (!(volume > 0)) {
          // Built-in .geo kernel: no exact volume (the OCC query logged an error: not the user's);
          // estimate from the bounding box.
          session->take_messages();
          double x0, y0, z0, x1, y1, z1;
          gmsh::model::getBoundingBox(-1, -1, x0, y0, z0, x1, y1, z1);
          volume = (x1 - x0) * (y1 - y0) * (z1 - z0);
        }
        part_volume = volume;
        const std::size_t target = options.target_tets.value_or(options.default_target_tets);
        size = options.size ? *options.size : size_for_target_tets(volume, target);
        // A thin part: a size from its volume puts far more triangles on its surfaces than the tets
        // asked for (a 0.001-thick plate at 3000 tets: 740k), and gmsh meshes for minutes.
        const double area = options.size ? 0 : cad_surface_area();
        session->take_messages();
        const double kMaxTrianglesPerTet = 20;
        if (area > 0 && expected_surface_triangles(area, size) > kMaxTrianglesPerTet * static_cast<double>(target)) {
          const double raised = std::sqrt(area / (0.433 * kMaxTrianglesPerTet * static_cast<double>(target)));
          const std::string warning = fmt::format(
              "the part is thin for {} tets: the size {:.3g} from its volume would put about {:.3g} triangles on its "
              "surfaces; the size is raised to {:.3g} (give --size, or more --tets, for tets across the thin parts)",
              target, size, expected_surface_triangles(area, size), raised);
          model.info.warnings.push_back(warning);
          callbacks.message(LogLevel::warning, warning);
          size = raised;
        }
        // A tiny size would mesh for hours (or gmsh would quietly clamp it): refused with the count.
        const double expected = 4.7 * volume / (size * size * size);
        if (options.size && volume > 0 && !(expected <= static_cast<double>(kMaxTets)))
          return fail(std::isfinite(expected)
                          ? fmt::format("the element size {:g} gives about {:.3g} tets, over the limit of {} tets", size,
                                        expected, kMaxTets)
                          : fmt::format("the element size {:g} gives more than 1e308 tets, over the limit of {} tets",
                                        size, kMaxTets));
      }
      scan_and_heal(options, size, *session, model.info);
      if (entity_tags(3).empty()) return fail("the file holds no volume after healing");
      gmsh::model::mesh::clear();
      set_meshing_options(options, size);
      const auto mesh_start = Clock::now();
      // One generate(3): meshing by dimension (generate(1), (2), (3)) would report progress but
      // gives another mesh (S7 at 30k: 31023 tets instead of 31031), which the journals' counts pin.
      // In a child process it reports progress from gmsh's lines and a cancel stops it.
      if (auto err = generate_3d(options, 4.7 * part_volume / (size * size * size), "mesh", callbacks, *session);
          !err.empty())
        return fail(err);
      model.info.mesh_seconds = seconds_since(mesh_start);
      run.algorithm3d = options.algorithm3d;
      run.threads = options.threads;
      run.size = size;
      run.optimise = to_string(options.optimise);
      if (options.optimise == TetOptimiser::extra) {
        const auto opt_start = Clock::now();
        extra_optimisation();
        run.optimise_seconds = seconds_since(opt_start);
        run.extra = true;
      }
    } else {
      run.algorithm3d = 0;
      run.threads = 0;
    }
    model.info.gmsh = run;

    // The steps after meshing take seconds at 350k tets: each report is a point where a cancel stops.
    callbacks.report_progress("load: tets", -1);
    auto extracted = extract_mesh(file);
    if (!extracted) return fail(extracted.error().message.substr(file.size() + 2));
    TetShapeSummary shapes = summarise_tet_shapes(extracted->points, extracted->tets, options.mesh.flat_shape);
    if (cad && shapes.flat_count > 0 && options.optimise != TetOptimiser::none && !run.extra) {
      // gmsh's optimiser left a flat tet: more passes of it and node relocation often remove it.
      const auto opt_start = Clock::now();
      extra_optimisation();
      run.optimise_seconds = seconds_since(opt_start);
      run.extra = true;
      model.info.gmsh = run;
      extracted = extract_mesh(file);
      if (!extracted) return fail(extracted.error().message.substr(file.size() + 2));
      shapes = summarise_tet_shapes(extracted->points, extracted->tets, options.mesh.flat_shape);
    }
    if (cad && shapes.flat_count > 0)
      return fail(describe_flat_tets(*extracted, shapes, model.info.cad_defects, run.size, run.extra));
    model.info.min_tet_shape = shapes.min_shape;
    model.info.sliver_tets = shapes.slivers;
    auto built = build_tet_mesh(extracted->points, extracted->tets, options.mesh);
    if (!built) return fail(built.error().message);
    if (cad && options.refine_thin_walls) {
      callbacks.report_progress("load: walls", -1);
      const ThinWallRemesh remesh = remesh_thin_walls(built->mesh, run.size, options, callbacks, *session);
      if (!remesh.message.empty()) {
        model.info.warnings.push_back(remesh.message);
        callbacks.message(LogLevel::warning, remesh.message);
      }
      if (remesh.remeshed) {
        run.thin_wall_size = remesh.smallest_size;
        model.info.gmsh = run;
        extracted = extract_mesh(file);
        if (!extracted) return fail(extracted.error().message.substr(file.size() + 2));
        shapes = summarise_tet_shapes(extracted->points, extracted->tets, options.mesh.flat_shape);
        if (shapes.flat_count > 0)
          return fail(describe_flat_tets(*extracted, shapes, model.info.cad_defects, run.size, run.extra));
        model.info.min_tet_shape = shapes.min_shape;
        model.info.sliver_tets = shapes.slivers;
        built = build_tet_mesh(extracted->points, extracted->tets, options.mesh);
        if (!built) return fail(built.error().message);
      }
    }
    model.info.flipped_tets = built->flipped_tets;
    model.info.unreferenced_vertices = built->unreferenced_vertices;
    model.info.warnings.insert(model.info.warnings.end(), built->warnings.begin(), built->warnings.end());
    model.mesh = std::move(built->mesh);

    std::vector<std::size_t> boundary_triangles, node_tags;
    gmsh::model::mesh::getElementsByType(2, boundary_triangles, node_tags);
    if (!cad && boundary_triangles.empty()) {
      // A bare tet mesh: find the surfaces from the boundary's dihedral angles.
      auto labels = detect_surface_labels(model.mesh, FeatureDetectionOptions{options.feature_angle_deg});
      TopologyOptions topo;
      topo.source = "features";
      topo.tagging = options.features;
      auto geometry = build_topology_from_face_labels(model.mesh, labels, topo);
      if (!geometry) return fail(geometry.error().message);
      model.geometry = std::move(*geometry);
    } else {
      callbacks.report_progress("load: surfaces", -1);
      auto geometry = classify_on_entities(file, model.mesh, *extracted, options);
      if (!geometry) return fail(geometry.error().message.substr(file.size() + 2));
      model.geometry = std::move(*geometry);
      model.geometry.source = cad ? "cad" : "msh";
    }
    curve_tags = entity_tags(1);
    surface_tags = entity_tags(2);
    keep_gmsh_model = cad;
    for (const auto& m : session->take_messages())
      if (m.rfind("Warning", 0) == 0) {
        model.info.warnings.push_back("gmsh: " + m);
        callbacks.message(LogLevel::warning, "gmsh: " + m);
      }
  } catch (...) {
    return fail(describe_current_exception());
  }

  if (keep_gmsh_model) {
    model.geometry.cad = std::make_shared<GmshCadProjector>(session, model_name, curve_tags, surface_tags);
  } else {
    try {
      gmsh::model::setCurrent(model_name);
      gmsh::model::remove();
    } catch (...) {
    }
  }
  lock.unlock();
  if (keep_gmsh_model) {
    callbacks.report_progress("load: curves", -1);
    tag_features(model.mesh, model.geometry, options.features);
  }
  callbacks.report_progress("load", 1);
  model.info.load_seconds = seconds_since(start);
  return model;
}

}  // namespace dualblock
