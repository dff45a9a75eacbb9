#include "dualblock/geometry/projection.h"

#include <cassert>
#include <utility>

namespace dualblock {
namespace {

double squared(const Vec3& v) { return dot(v, v); }

Aabb triangle_box(const TetMesh& mesh, BoundaryFaceId f) {
  Aabb box;
  for (VertexId v : mesh.boundary_face_vertices(f)) box.extend(mesh.point(v));
  return box;
}

std::pair<double, Vec3> face_closest(const TetMesh& mesh, BoundaryFaceId f, const Vec3& p) {
  const auto v = mesh.boundary_face_vertices(f);
  const Vec3 q = closest_point_on_triangle(p, mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]));
  return {squared(q - p), q};
}

}  // namespace

Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = dot(ab, ab);
  if (len2 <= 0) return a;
  const double t = dot(p - a, ab) / len2;
  if (t <= 0) return a;
  if (t >= 1) return b;
  return a + t * ab;
}

// Ericson, Real-Time Collision Detection, 5.1.5: Voronoi regions of the triangle's features.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double denom = d1 - d3;
    return denom > 0 ? a + (d1 / denom) * ab : a;
  }
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double denom = d2 - d6;
    return denom > 0 ? a + (d2 / denom) * ac : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double denom = (d4 - d3) + (d5 - d6);
    return denom > 0 ? b + ((d4 - d3) / denom) * (c - b) : b;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) {
    // Degenerate (collinear) triangle: the best of its three edges.
    const Vec3 candidates[3] = {closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c),
                                closest_point_on_segment(p, c, a)};
    Vec3 best = candidates[0];
    for (const Vec3& q : candidates) {
      if (squared(q - p) < squared(best - p)) best = q;
    }
    return best;
  }
  const double denom = 1.0 / sum;
  const double v = vb * denom, w = vc * denom;
  return a + v * ab + w * ac;
}

BoundaryProjector::BoundaryProjector(const TetMesh& mesh, const GeometryModel& geometry)
    : mesh_(mesh), geometry_(geometry) {
  const std::size_t nf = mesh.num_boundary_faces();
  std::vector<Aabb> boxes(nf);
  for (std::size_t f = 0; f < nf; ++f) boxes[f] = triangle_box(mesh, BoundaryFaceId(static_cast<std::uint32_t>(f)));
  boundary_tree_ = AabbTree(boxes);

  surface_trees_.reserve(geometry.surfaces.size());
  for (const GeomSurface& surface : geometry.surfaces) {
    std::vector<Aabb> surface_boxes;
    surface_boxes.reserve(surface.faces.size());
    for (BoundaryFaceId f : surface.faces) surface_boxes.push_back(boxes[f.index()]);
    surface_trees_.emplace_back(surface_boxes);
  }
  curve_trees_.reserve(geometry.curves.size());
  for (const GeomCurve& curve : geometry.curves) {
    std::vector<Aabb> segment_boxes(curve.segments.size());
    for (std::size_t i = 0; i < curve.segments.size(); ++i) {
      segment_boxes[i].extend(mesh.point(curve.segments[i][0]));
      segment_boxes[i].extend(mesh.point(curve.segments[i][1]));
    }
    curve_trees_.emplace_back(segment_boxes);
  }
}

ProjectionResult BoundaryProjector::project_on_surface(SurfaceId surface, const Vec3& p) const {
  assert(surface.index() < geometry_.surfaces.size());
  if (surface.index() >= geometry_.surfaces.size()) return {p, std::numeric_limits<double>::infinity()};
  if (geometry_.cad) {
    const Vec3 q = geometry_.cad->project_on_surface(surface, p);
    return {q, norm(q - p)};
  }
  const auto& faces = geometry_.surfaces[surface.index()].faces;
  const AabbNearest nearest = surface_trees_[surface.index()].nearest(
      p, [&](std::uint32_t i, const Vec3& x) { return face_closest(mesh_, faces[i], x); });
  if (nearest.primitive == std::numeric_limits<std::uint32_t>::max()) return {p, std::numeric_limits<double>::infinity()};
  return {nearest.point, norm(nearest.point - p)};
}

ProjectionResult BoundaryProjector::project_on_curve(CurveId curve, const Vec3& p) const {
  assert(curve.index() < geometry_.curves.size());
  if (curve.index() >= geometry_.curves.size()) return {p, std::numeric_limits<double>::infinity()};
  if (geometry_.cad) {
    const Vec3 q = geometry_.cad->project_on_curve(curve, p);
    return {q, norm(q - p)};
  }
  const auto& segments = geometry_.curves[curve.index()].segments;
  const AabbNearest nearest = curve_trees_[curve.index()].nearest(p, [&](std::uint32_t i, const Vec3& x) {
    const Vec3 q = closest_point_on_segment(x, mesh_.point(segments[i][0]), mesh_.point(segments[i][1]));
    return std::pair<double, Vec3>{squared(q - x), q};
  });
  if (nearest.primitive == std::numeric_limits<std::uint32_t>::max()) return {p, std::numeric_limits<double>::infinity()};
  return {nearest.point, norm(nearest.point - p)};
}

namespace {

// The trimmed projection shared by surfaces and curves: `closest` finds the nearest point of the
// entity's triangles / segments, `cad` projects on the (untrimmed) CAD entity, `edge` is the length
// of a triangle's / segment's edge. The CAD's projection of p counts when it lies on the triangles
// (within a quarter of an edge: the chord error of a resolved curvature is far smaller); else the
// CAD projection of the nearest triangle point, which stays on the face.
template <class Closest, class Cad, class Edge>
ProjectionResult trimmed_projection(const Vec3& p, bool has_cad, const Closest& closest, const Cad& cad, const Edge& edge) {
  const AabbNearest nearest = closest(p);
  if (nearest.primitive == std::numeric_limits<std::uint32_t>::max()) {
    if (!has_cad) return {p, std::numeric_limits<double>::infinity()};
    const Vec3 q = cad(p);
    return {q, norm(q - p)};
  }
  if (!has_cad) return {nearest.point, norm(nearest.point - p)};
  const Vec3 q = cad(p);
  const double h = edge(nearest.primitive);
  if (closest(q).squared_distance <= 0.0625 * h * h) return {q, norm(q - p)};
  const Vec3 on_entity = cad(nearest.point);
  return {on_entity, norm(on_entity - p)};
}

}  // namespace

ProjectionResult BoundaryProjector::project_on_trimmed_surface(SurfaceId surface, const Vec3& p) const {
  assert(surface.index() < geometry_.surfaces.size());
  if (surface.index() >= geometry_.surfaces.size()) return {p, std::numeric_limits<double>::infinity()};
  const auto& faces = geometry_.surfaces[surface.index()].faces;
  const AabbTree& tree = surface_trees_[surface.index()];
  return trimmed_projection(
      p, geometry_.cad != nullptr,
      [&](const Vec3& x) { return tree.nearest(x, [&](std::uint32_t i, const Vec3& y) { return face_closest(mesh_, faces[i], y); }); },
      [&](const Vec3& x) { return geometry_.cad->project_on_surface(surface, x); },
      [&](std::uint32_t i) {
        const auto v = mesh_.boundary_face_vertices(faces[i]);
        return (norm(mesh_.point(v[0]) - mesh_.point(v[1])) + norm(mesh_.point(v[1]) - mesh_.point(v[2])) +
                norm(mesh_.point(v[2]) - mesh_.point(v[0]))) / 3;
      });
}

ProjectionResult BoundaryProjector::project_on_trimmed_curve(CurveId curve, const Vec3& p) const {
  assert(curve.index() < geometry_.curves.size());
  if (curve.index() >= geometry_.curves.size()) return {p, std::numeric_limits<double>::infinity()};
  const auto& segments = geometry_.curves[curve.index()].segments;
  const AabbTree& tree = curve_trees_[curve.index()];
  return trimmed_projection(
      p, geometry_.cad != nullptr,
      [&](const Vec3& x) {
        return tree.nearest(x, [&](std::uint32_t i, const Vec3& y) {
          const Vec3 q = closest_point_on_segment(y, mesh_.point(segments[i][0]), mesh_.point(segments[i][1]));
          return std::pair<double, Vec3>{squared(q - y), q};
        });
      },
      [&](const Vec3& x) { return geometry_.cad->project_on_curve(curve, x); },
      [&](std::uint32_t i) { return norm(mesh_.point(segments[i][1]) - mesh_.point(segments[i][0])); });
}

BoundaryProjectionResult BoundaryProjector::project_on_boundary(const Vec3& p) const {
  BoundaryProjectionResult result = project_on_boundary_facets(p);
  if (geometry_.cad && result.surface.valid()) {
    result.point = geometry_.cad->project_on_surface(result.surface, p);
    result.distance = norm(result.point - p);
  }
  return result;
}

BoundaryProjectionResult BoundaryProjector::project_on_boundary_facets(const Vec3& p) const {
  const AabbNearest nearest = boundary_tree_.nearest(p, [&](std::uint32_t i, const Vec3& x) {
    return face_closest(mesh_, BoundaryFaceId(i), x);
  });
  BoundaryProjectionResult result;
  if (nearest.primitive == std::numeric_limits<std::uint32_t>::max()) {
    result.point = p;
    return result;
  }
  result.face = BoundaryFaceId(nearest.primitive);
  if (nearest.primitive < geometry_.face_surface.size()) result.surface = geometry_.face_surface[nearest.primitive];
  result.point = nearest.point;
  result.distance = norm(result.point - p);
  return result;
}

}  // namespace dualblock
