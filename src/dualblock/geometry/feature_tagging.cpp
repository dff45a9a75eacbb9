#include "dualblock/geometry/feature_tagging.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <utility>


namespace dualblock {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  const double c = std::clamp(dot(normalized(a), normalized(b)), -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

std::uint64_t edge_key(VertexId a, VertexId b) {
  if (b < a) std::swap(a, b);
  return (std::uint64_t{a.value} << 32) | b.value;
}

// Boundary faces around every curve segment, found by hashing the segments and scanning the
// boundary faces once: O(#segments + #BF). Faces are listed in ascending id.
std::unordered_map<std::uint64_t, std::vector<BoundaryFaceId>> segment_faces(const TetMesh& mesh,
                                                                             const GeometryModel& geometry) {
  std::unordered_map<std::uint64_t, std::vector<BoundaryFaceId>> faces;
  for (const GeomCurve& curve : geometry.curves) {
    for (const auto& segment : curve.segments) faces.try_emplace(edge_key(segment[0], segment[1]));
  }
  for (std::size_t f = 0; f < mesh.num_boundary_faces(); ++f) {
    const BoundaryFaceId id(static_cast<std::uint32_t>(f));
    const auto v = mesh.boundary_face_vertices(id);
    for (int i = 0; i < 3; ++i) {
      const auto it = faces.find(edge_key(v[i], v[(i + 1) % 3]));
      if (it != faces.end()) it->second.push_back(id);
    }
  }
  return faces;
}

// Largest angle between the normals of two faces on different surfaces around one segment;
// negative when the segment has no such pair (not a boundary edge, or one surface only).
double segment_dihedral(const TetMesh& mesh, const GeometryModel& geometry, const std::vector<BoundaryFaceId>& faces) {
  double best = -1;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (std::size_t j = i + 1; j < faces.size(); ++j) {
      const bool have_surfaces = faces[i].index() < geometry.face_surface.size() &&
                                 faces[j].index() < geometry.face_surface.size();
      if (have_surfaces && geometry.face_surface[faces[i].index()] == geometry.face_surface[faces[j].index()]) continue;
      best = std::max(best, angle_deg(mesh.boundary_face_normal(faces[i]), mesh.boundary_face_normal(faces[j])));
    }
  }
  return best;
}

// +1 or -1: how the CAD normal of a surface points relative to the mesh's outward faces on it (a
// vote of up to 16 faces; the sign only, so no mesh size enters the angles). 0 when unknown.
int cad_normal_sign(const TetMesh& mesh, const GeometryModel& geometry, SurfaceId s) {
  const auto& faces = geometry.surfaces[s.index()].faces;
  if (faces.empty()) return 0;
  double vote = 0;
  const std::size_t step = std::max<std::size_t>(1, faces.size() / 16);
  for (std::size_t i = 0; i < faces.size(); i += step) {
    const auto v = mesh.boundary_face_vertices(faces[i]);
    const Vec3 c = (1.0 / 3) * (mesh.point(v[0]) + mesh.point(v[1]) + mesh.point(v[2]));
    vote += dot(geometry.cad->surface_normal(s, c), mesh.boundary_face_normal(faces[i]));
  }
  return vote > 0 ? 1 : vote < 0 ? -1 : 0;
}

// The dihedral angle of a curve from the CAD: the angle between the two surfaces' outward normals
// at kCadSamples points along the curve. False when the CAD cannot give it.
constexpr int kCadSamples = 16;
bool cad_dihedral(const TetMesh& mesh, const GeometryModel& geometry, CurveId c, std::vector<int>& signs, double& mean,
                  double& max_angle) {
  const GeomCurve& curve = geometry.curves[c.index()];
  if (curve.surfaces.size() != 2) return false;
  std::array<std::vector<Vec3>, 2> normals;
  for (int k = 0; k < 2; ++k) {
    const SurfaceId s = curve.surfaces[k];
    if (signs[s.index()] == 2) signs[s.index()] = cad_normal_sign(mesh, geometry, s);
    if (signs[s.index()] == 0) return false;
    normals[k] = geometry.cad->surface_normals_along(c, s, kCadSamples);
    if (normals[k].size() != static_cast<std::size_t>(kCadSamples)) return false;
  }
  const double sa = signs[curve.surfaces[0].index()], sb = signs[curve.surfaces[1].index()];
  double sum = 0;
  int count = 0;
  max_angle = 0;
  for (int i = 0; i < kCadSamples; ++i) {
    if (dot(normals[0][i], normals[0][i]) == 0 || dot(normals[1][i], normals[1][i]) == 0) continue;
    const double a = angle_deg(sa * normals[0][i], sb * normals[1][i]);
    sum += a;
    max_angle = std::max(max_angle, a);
    ++count;
  }
  if (count == 0) return false;
  mean = sum / count;
  return true;
}

void tag_curves(const TetMesh& mesh, GeometryModel& geometry, const FeatureTaggingOptions& options) {
  const auto faces = segment_faces(mesh, geometry);
  std::vector<int> signs(geometry.surfaces.size(), 2);  // 2: not yet asked
  for (GeomCurve& curve : geometry.curves) {
    if (curve.surfaces.size() < 2) {
      curve.kind = CurveKind::seam;
      curve.max_dihedral_deg = 0;
      curve.mean_dihedral_deg = 0;
      continue;
    }
    const CurveId id(static_cast<std::uint32_t>(&curve - geometry.curves.data()));
    double cad_mean = 0, cad_max = 0;
    if (geometry.cad && options.exact_angles && cad_dihedral(mesh, geometry, id, signs, cad_mean, cad_max)) {
      // A join drawn at exactly the threshold comes out a rounding error either side of it (MAMBO
      // S40's 30-degree arm foot: 30.000000001): it counts as at most the threshold, smooth.
      curve.kind = cad_mean <= options.smooth_angle_deg + 1e-6 ? CurveKind::smooth : CurveKind::sharp;
      curve.mean_dihedral_deg = cad_mean;
      curve.max_dihedral_deg = cad_max;
      curve.dihedral_from_cad = true;
      continue;
    }
    curve.dihedral_from_cad = false;
    double sum = 0, max_angle = 0;
    std::size_t count = 0;
    for (const auto& segment : curve.segments) {
      const double a = segment_dihedral(mesh, geometry, faces.at(edge_key(segment[0], segment[1])));
      if (a < 0) continue;
      sum += a;
      max_angle = std::max(max_angle, a);
      ++count;
    }
    const double mean = count > 0 ? sum / static_cast<double>(count) : 0.0;
    // A curve with no measurable segment keeps the conservative choice: a feature.
    curve.kind = (count > 0 && mean < options.smooth_angle_deg) ? CurveKind::smooth : CurveKind::sharp;
    curve.max_dihedral_deg = max_angle;
    curve.mean_dihedral_deg = mean;
  }
}

// Mesh vertex of a geometric vertex: the endpoint of the given segments nearest to its position
// (exactly it when the model was built from the mesh); ties go to the smallest id.
VertexId mesh_vertex_of(const TetMesh& mesh, const GeomVertex& vertex, const std::vector<const GeomCurve*>& curves) {
  VertexId best;
  double best_d = std::numeric_limits<double>::infinity();
  for (const GeomCurve* curve : curves) {
    for (const auto& segment : curve->segments) {
      for (VertexId v : segment) {
        const double d = norm(mesh.point(v) - vertex.position);
        if (d < best_d || (d == best_d && v < best)) {
          best_d = d;
          best = v;
        }
      }
    }
  }
  return best;
}

void tag_corners(const TetMesh& mesh, GeometryModel& geometry, const FeatureTaggingOptions& options) {
  const std::size_t nv = geometry.vertices.size();
  std::vector<std::size_t> all_curve_ends(nv, 0), sharp_ends(nv, 0);
  std::vector<std::vector<const GeomCurve*>> sharp_curves(nv);
  for (const GeomCurve& curve : geometry.curves) {
    for (GeomVertexId g : curve.vertices) {
      if (!g.valid() || g.index() >= nv) continue;
      const std::size_t ends = curve.vertices.size() == 1 ? 2 : 1;
      all_curve_ends[g.index()] += ends;
      if (curve.kind != CurveKind::sharp) continue;
      sharp_ends[g.index()] += ends;
      auto& list = sharp_curves[g.index()];
      if (std::find(list.begin(), list.end(), &curve) == list.end()) list.push_back(&curve);
    }
  }
  for (std::size_t g = 0; g < nv; ++g) {
    GeomVertex& vertex = geometry.vertices[g];
    const bool isolated = all_curve_ends[g] == 0 && vertex.curves.empty();
    if (sharp_ends[g] != 2) {
      vertex.corner = isolated || sharp_ends[g] != 0;
      continue;
    }
    // Two sharp curve ends: a corner unless the curve continues with a small turn.
    const VertexId m = mesh_vertex_of(mesh, vertex, sharp_curves[g]);
    std::vector<Vec3> tangents;  // pointing away from the vertex along each curve
    for (const GeomCurve* curve : sharp_curves[g]) {
      for (const auto& segment : curve->segments) {
        if (segment[0] == m) tangents.push_back(mesh.point(segment[1]) - mesh.point(m));
        if (segment[1] == m) tangents.push_back(mesh.point(segment[0]) - mesh.point(m));
      }
    }
    if (tangents.size() != 2) {
      vertex.corner = true;
      continue;
    }
    const double turn = angle_deg(tangents[0], -1.0 * tangents[1]);
    vertex.corner = turn > options.corner_angle_deg;
  }
}

}  // namespace

void tag_features(const TetMesh& mesh, GeometryModel& geometry, const FeatureTaggingOptions& options) {
  tag_curves(mesh, geometry, options);
  tag_corners(mesh, geometry, options);
}

}  // namespace dualblock
