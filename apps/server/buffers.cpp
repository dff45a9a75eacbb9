#include "buffers.h"

#include "dualblock/mesh/plane_section.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

namespace dualblock::server {

namespace {

void push3(std::vector<float>& out, const Vec3& p) {
  out.push_back(static_cast<float>(p[0]));
  out.push_back(static_cast<float>(p[1]));
  out.push_back(static_cast<float>(p[2]));
}
}  // namespace

void BufferWriter::add_raw(const std::string& name, const char* type, const void* data, std::size_t count) {
  arrays_.push_back({{"name", name}, {"type", type}, {"count", count}, {"offset", data_.size()}});
  data_.append(static_cast<const char*>(data), 4 * count);
}
void BufferWriter::add(const std::string& name, const std::vector<float>& v) { add_raw(name, "f32", v.data(), v.size()); }
void BufferWriter::add(const std::string& name, const std::vector<std::uint32_t>& v) {
  add_raw(name, "u32", v.data(), v.size());
}
void BufferWriter::add(const std::string& name, const std::vector<std::int32_t>& v) {
  add_raw(name, "i32", v.data(), v.size());
}

std::string BufferWriter::finish() const {
  std::string header = nlohmann::json{{"arrays", arrays_}, {"meta", meta_}}.dump();
  header.append((4 - header.size() % 4) % 4, ' ');
  std::string out = "DBB1";
  const auto size = static_cast<std::uint32_t>(header.size());
  out.append(reinterpret_cast<const char*>(&size), 4);
  out += header;
  out += data_;
  return out;
}

ParsedBuffer parse_buffer(const std::string& bytes) {
  ParsedBuffer parsed;
  if (bytes.size() < 8 || bytes.compare(0, 4, "DBB1") != 0) return parsed;
  std::uint32_t size = 0;
  std::memcpy(&size, bytes.data() + 4, 4);
  if (8 + std::size_t(size) > bytes.size()) return parsed;
  parsed.header = nlohmann::json::parse(bytes.substr(8, size), nullptr, false);
  if (parsed.header.is_discarded()) return parsed;
  parsed.data = bytes.substr(8 + size);
  parsed.ok = true;
  return parsed;
}

namespace {
template <class T>
std::vector<T> read_array(const ParsedBuffer& b, const std::string& name) {
  if (!b.ok) return {};
  for (const auto& a : b.header["arrays"]) {
    if (a["name"] != name) continue;
    const std::size_t count = a["count"], offset = a["offset"];
    if (offset + 4 * count > b.data.size()) return {};
    std::vector<T> out(count);
    std::memcpy(out.data(), b.data.data() + offset, 4 * count);
    return out;
  }
  return {};
}
}  // namespace

std::vector<float> ParsedBuffer::f32(const std::string& name) const { return read_array<float>(*this, name); }
std::vector<std::uint32_t> ParsedBuffer::u32(const std::string& name) const {
  return read_array<std::uint32_t>(*this, name);
}
std::size_t ParsedBuffer::count(const std::string& name) const {
  if (!ok) return 0;
  for (const auto& a : header["arrays"])
    if (a["name"] == name) return a["count"].get<std::size_t>();
  return 0;
}

std::string boundary_buffer(const Model& model) {
  const TetMesh& mesh = model.mesh;
  const std::size_t nf = mesh.num_boundary_faces();
  std::vector<std::uint32_t> compact(mesh.num_vertices(), kInvalidIndex);
  std::vector<float> positions;
  std::vector<std::uint32_t> triangles, surface, face_tet;
  triangles.reserve(3 * nf);
  surface.reserve(nf);
  face_tet.reserve(nf);
  auto index_of = [&](VertexId v) {
    std::uint32_t& c = compact[v.index()];
    if (c == kInvalidIndex) {
      c = static_cast<std::uint32_t>(positions.size() / 3);
      push3(positions, mesh.point(v));
    }
    return c;
  };
  for (std::size_t f = 0; f < nf; ++f) {
    const BoundaryFaceId face(static_cast<std::uint32_t>(f));
    for (VertexId v : mesh.boundary_face_vertices(face)) triangles.push_back(index_of(v));
    const auto& fs = model.geometry.face_surface;
    surface.push_back(f < fs.size() && fs[f].valid() ? fs[f].index() : kInvalidIndex);
    face_tet.push_back(mesh.boundary_face_tet(face).index());
  }
  std::vector<std::uint32_t> segments, segment_curve;
  for (std::size_t c = 0; c < model.geometry.curves.size(); ++c) {
    const auto& curve = model.geometry.curves[c];
    if (curve.kind != CurveKind::sharp) continue;
    for (const auto& s : curve.segments) {
      if (compact[s[0].index()] == kInvalidIndex || compact[s[1].index()] == kInvalidIndex) continue;
      segments.push_back(compact[s[0].index()]);
      segments.push_back(compact[s[1].index()]);
      segment_curve.push_back(static_cast<std::uint32_t>(c));
    }
  }
  // The CAD vertices, in id order: a violation names them, the UI marks and labels them.
  std::vector<float> vertex_positions;
  for (const auto& v : model.geometry.vertices) push3(vertex_positions, v.position);
  BufferWriter w;
  w.add("positions", positions);
  w.add("triangles", triangles);
  w.add("surface", surface);
  w.add("face_tet", face_tet);
  w.add("segments", segments);
  w.add("segment_curve", segment_curve);
  w.add("geom_vertices", vertex_positions);
  const auto bb = mesh.bounding_box();
  w.meta() = {{"vertices", positions.size() / 3},
              {"triangles", nf},
              {"surfaces", model.geometry.surfaces.size()},
              {"bbox", bb},
              {"tets", mesh.num_tets()}};
  return w.finish();
}

std::string singularity_buffer(const TetMesh& mesh, const SingularityGraph& graph) {
  std::vector<float> positions, point_positions;
  std::vector<std::uint32_t> offsets{0}, mixed, point_boundary;
  std::vector<std::int32_t> valence;
  for (const auto& line : graph.lines) {
    // ends[0] -> tet centroids -> ends[1] (a loop closes on its first centroid).
    push3(positions, line.ends[0].position);
    for (TetId t : line.tets) push3(positions, mesh.tet_centroid(t));
    push3(positions, line.ends[1].position);
    offsets.push_back(static_cast<std::uint32_t>(positions.size() / 3));
    valence.push_back(line.valence);
    mixed.push_back(line.mixed_3_5 ? 1 : 0);
  }
  for (const auto& point : graph.points) {
    push3(point_positions, point.position);
    point_boundary.push_back(point.boundary ? 1 : 0);
  }
  BufferWriter w;
  w.add("positions", positions);
  w.add("line_offsets", offsets);
  w.add("valence", valence);
  w.add("mixed", mixed);
  w.add("point_positions", point_positions);
  w.add("point_boundary", point_boundary);
  w.meta() = {{"lines", graph.lines.size()}, {"points", graph.points.size()}};
  return w.finish();
}

std::string frames_buffer(const TetMesh& mesh, const FrameField& field, const Vec3& at, double radius,
                          std::size_t max_count) {
  std::vector<std::pair<double, std::uint32_t>> near;
  const double r2 = radius * radius;
  for (std::size_t v = 0; v < mesh.num_vertices() && v < field.size(); ++v) {
    const Vec3 d = mesh.points()[v] - at;
    const double d2 = dot(d, d);
    if (d2 <= r2) near.emplace_back(d2, static_cast<std::uint32_t>(v));
  }
  if (near.size() > max_count) {
    std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(max_count), near.end());
    near.resize(max_count);
  }
  std::sort(near.begin(), near.end());
  std::vector<float> positions, axes;
  for (const auto& [d2, v] : near) {
    push3(positions, mesh.points()[v]);
    const Eigen::Matrix3d m = field.rotations[v].toRotationMatrix();
    for (int k = 0; k < 3; ++k) push3(axes, {m(0, k), m(1, k), m(2, k)});
  }
  BufferWriter w;
  w.add("positions", positions);
  w.add("axes", axes);
  w.meta() = {{"count", near.size()}, {"at", at}, {"radius", radius}};
  return w.finish();
}

std::string sheet_buffer(const DualSheet& sheet, std::uint32_t id, const nlohmann::json& summary) {
  std::vector<float> positions;
  positions.reserve(3 * sheet.surface_points.size());
  for (const auto& p : sheet.surface_points) push3(positions, p);
  std::vector<std::uint32_t> triangles;
  triangles.reserve(3 * sheet.surface_triangles.size());
  for (const auto& t : sheet.surface_triangles) triangles.insert(triangles.end(), t.begin(), t.end());
  BufferWriter w;
  w.add("positions", positions);
  w.add("triangles", triangles);
  w.meta() = summary;
  w.meta()["id"] = id;
  w.meta()["start_normal"] = sheet.start_normal;
  w.meta()["start_point"] = sheet.start_point;
  return w.finish();
}

std::string zones_buffer(const TetMesh& mesh, const DualStructure& dual, const nlohmann::json& validity) {
  const std::size_t nf = mesh.num_boundary_faces();
  std::vector<std::uint32_t> zone(nf, kInvalidIndex);
  for (std::size_t f = 0; f < nf; ++f) {
    const BoundaryFaceId face(static_cast<std::uint32_t>(f));
    const TetId t = mesh.boundary_face_tet(face);
    ZoneId z = t.index() < dual.tet_zone.size() ? dual.tet_zone[t.index()] : ZoneId::invalid();
    // A sheet tet has no zone: colour it like a zoned tet around its vertices (no grey seams).
    for (VertexId v : mesh.boundary_face_vertices(face)) {
      if (z.valid()) break;
      for (TetId n : mesh.vertex_tets(v))
        if (dual.tet_zone[n.index()].valid()) {
          z = dual.tet_zone[n.index()];
          break;
        }
    }
    zone[f] = z.value;
  }
  std::vector<std::uint32_t> zone_dim;
  std::vector<float> zone_inside;
  for (const auto& z : dual.zones) {
    zone_dim.push_back(z.dim);
    push3(zone_inside, z.inside);
  }
  BufferWriter w;
  w.add("zone", zone);
  w.add("zone_dim", zone_dim);
  w.add("zone_inside", zone_inside);
  w.meta() = {{"zones", dual.zones.size()}, {"validity", validity}};
  return w.finish();
}

std::string section_buffer(const TetMesh& mesh, const Vec3& origin, const Vec3& normal, const DualStructure* dual) {
  const PlaneSection section = section_tets_by_plane(mesh, origin, normal);
  std::vector<float> positions;
  positions.reserve(3 * section.points.size());
  for (const Vec3& p : section.points) push3(positions, p);
  std::vector<std::uint32_t> triangles, tet_of, zone_of;
  triangles.reserve(3 * section.triangles.size());
  for (const auto& tri : section.triangles) triangles.insert(triangles.end(), tri.begin(), tri.end());
  for (TetId t : section.triangle_tet) {
    tet_of.push_back(t.value);
    zone_of.push_back(dual && t.index() < dual->tet_zone.size() ? dual->tet_zone[t.index()].value : kInvalidIndex);
  }
  BufferWriter w;
  w.add("positions", positions);
  w.add("triangles", triangles);
  w.add("tet", tet_of);
  w.add("zone", zone_of);
  w.meta() = {{"triangles", tet_of.size()}, {"origin", origin}, {"normal", section.normal}};
  return w.finish();
}

std::string blocks_buffer(const BlockStructure& blocks, const nlohmann::json& summary) {
  std::vector<float> corners, jacobian;
  for (const auto& block : blocks.blocks) {
    for (std::uint32_t node : block.nodes) push3(corners, blocks.nodes[node].position);
    jacobian.push_back(static_cast<float>(block.min_corner_jacobian));
  }
  BufferWriter w;
  w.add("corners", corners);
  w.add("jacobian", jacobian);
  w.meta() = summary;
  w.meta()["count"] = blocks.blocks.size();
  return w.finish();
}

nlohmann::json jacobian_histogram(const std::vector<double>& sj, int bins) {
  nlohmann::json out = {{"bins", nlohmann::json::array()}};
  std::vector<std::size_t> count(bins, 0);
  double min = sj.empty() ? 0 : 1e300, sum = 0;
  std::size_t inverted = 0;
  for (double v : sj) {
    const int b = std::clamp(static_cast<int>(std::floor((v + 1) / 2 * bins)), 0, bins - 1);
    ++count[b];
    min = std::min(min, v);
    sum += v;
    inverted += v <= 0;
  }
  for (int b = 0; b < bins; ++b)
    out["bins"].push_back({{"lo", -1 + 2.0 * b / bins}, {"hi", -1 + 2.0 * (b + 1) / bins}, {"count", count[b]}});
  out["min"] = min;
  out["mean"] = sj.empty() ? 0 : sum / sj.size();
  out["inverted"] = inverted;
  return out;
}

std::string hex_buffer(const HexMesh& hex, const std::vector<double>& sj, const nlohmann::json& summary) {
  std::vector<std::uint32_t> compact(hex.points.size(), kInvalidIndex), quads, quad_hex;
  std::vector<float> positions, jac, centroids;
  for (const auto& q : hex.boundary) {
    for (std::uint32_t node : q.nodes) {
      if (compact[node] == kInvalidIndex) {
        compact[node] = static_cast<std::uint32_t>(positions.size() / 3);
        push3(positions, hex.points[node]);
      }
      quads.push_back(compact[node]);
    }
    quad_hex.push_back(q.hex);
  }
  for (std::size_t h = 0; h < hex.hexes.size(); ++h) {
    jac.push_back(h < sj.size() ? static_cast<float>(sj[h]) : 0.f);
    Vec3 c{0, 0, 0};
    for (std::uint32_t node : hex.hexes[h]) c = c + 0.125 * hex.points[node];
    push3(centroids, c);
  }
  BufferWriter w;
  w.add("positions", positions);
  w.add("quads", quads);
  w.add("quad_hex", quad_hex);
  w.add("jacobian", jac);
  w.add("centroids", centroids);
  w.meta() = summary;
  w.meta()["hexes"] = hex.hexes.size();
  w.meta()["histogram"] = jacobian_histogram(sj);
  return w.finish();
}

std::string hex_section_buffer(const HexMesh& hex, const Vec3& origin, const Vec3& normal_in) {
  const Vec3 n = normalized(normal_in);
  // VTK hexahedron faces, outward for a positively oriented hex.
  constexpr int kFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  std::vector<std::uint32_t> compact(hex.points.size(), kInvalidIndex), quads, quad_hex;
  std::vector<float> positions;
  std::size_t cut = 0;
  for (std::size_t h = 0; h < hex.hexes.size(); ++h) {
    bool below = false, above = false;
    for (std::uint32_t node : hex.hexes[h]) (dot(hex.points[node] - origin, n) < 0 ? below : above) = true;
    if (!below || !above) continue;
    ++cut;
    for (const auto& f : kFaces) {
      for (int k : f) {
        const std::uint32_t node = hex.hexes[h][k];
        if (compact[node] == kInvalidIndex) {
          compact[node] = static_cast<std::uint32_t>(positions.size() / 3);
          push3(positions, hex.points[node]);
        }
        quads.push_back(compact[node]);
      }
      quad_hex.push_back(static_cast<std::uint32_t>(h));
    }
  }
  BufferWriter w;
  w.add("positions", positions);
  w.add("quads", quads);
  w.add("quad_hex", quad_hex);
  w.meta() = {{"hexes", cut}};
  return w.finish();
}

}  // namespace dualblock::server
