#include "dualblock/mesh/wall_thickness.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

namespace dualblock {

namespace {

struct RayHit {
  double distance = std::numeric_limits<double>::infinity();
  std::uint32_t tets = 0;
  double edge_length_sum = 0;  // of the crossed tets' mean edge lengths
  BoundaryFaceId exit;
};

double mean_edge_length(const TetMesh& mesh, TetId t) {
  const auto v = mesh.tet_vertices(t);
  double sum = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) sum += norm(mesh.point(v[a]) - mesh.point(v[b]));
  return sum / 6;
}

// Walks the ray origin + s * dir (s > 0) from tet `t`, entered through local face `entry`, to the
// boundary face it leaves through. Each step leaves the current tet through the face its line meets
// first beyond the entry; bounded by the tet count (a ray through an edge could otherwise cycle).
RayHit walk_ray(const TetMesh& mesh, TetId t, int entry, const Vec3& origin, const Vec3& dir) {
  RayHit hit;
  double s_in = 0;
  for (std::size_t step = 0; step < mesh.num_tets() && t.valid(); ++step) {
    ++hit.tets;
    hit.edge_length_sum += mean_edge_length(mesh, t);
    int exit = -1;
    double s_exit = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 4; ++k) {
      if (k == entry) continue;
      const auto f = mesh.tet_face_vertices(t, k);  // outward
      const Vec3& a = mesh.point(f[0]);
      const Vec3 n = cross(mesh.point(f[1]) - a, mesh.point(f[2]) - a);
      const double along = dot(dir, n);
      if (!(along > 0)) continue;  // the ray does not leave through this face
      const double s = dot(a - origin, n) / along;
      if (s < s_exit) s_exit = s, exit = k;
    }
    if (exit < 0) return hit;  // degenerate tet: give up on this ray
    s_in = std::max(s_in, s_exit);
    const TetId next = mesh.tet_neighbour(t, exit);
    if (!next.valid()) {
      hit.distance = s_in;
      hit.exit = mesh.boundary_face_of(t, exit);
      return hit;
    }
    entry = mesh.tet_neighbour_face(t, exit);
    t = next;
  }
  return hit;
}

}  // namespace

WallThickness measure_wall_thickness(const TetMesh& mesh, const WallThicknessOptions& options) {
  const std::size_t num_faces = mesh.num_boundary_faces();
  WallThickness out;
  out.face_thickness.assign(num_faces, std::numeric_limits<double>::infinity());
  out.face_tets_crossed.assign(num_faces, 0);
  out.face_edges_across.assign(num_faces, std::numeric_limits<double>::infinity());
  std::vector<BoundaryFaceId> exits(num_faces);
  tbb::parallel_for(std::size_t(0), num_faces, [&](std::size_t i) {
    const BoundaryFaceId f(static_cast<std::uint32_t>(i));
    const auto v = mesh.boundary_face_vertices(f);
    const Vec3 centre = (1.0 / 3.0) * (mesh.point(v[0]) + mesh.point(v[1]) + mesh.point(v[2]));
    const Vec3 inward = -1.0 * mesh.boundary_face_normal(f);
    const RayHit hit = walk_ray(mesh, mesh.boundary_face_tet(f), mesh.boundary_face_local(f), centre, inward);
    if (!hit.exit.valid() || !std::isfinite(hit.distance)) return;
    if (dot(mesh.boundary_face_normal(hit.exit), inward) < -options.opposite_cos) return;  // not opposite
    out.face_thickness[i] = hit.distance;
    out.face_tets_crossed[i] = hit.tets;
    out.face_edges_across[i] = hit.distance / (hit.edge_length_sum / hit.tets);
    exits[i] = hit.exit;
  });
  double area = 0, thin_area = 0;
  const auto sample = [&](std::size_t i) {
    const BoundaryFaceId f(static_cast<std::uint32_t>(i));
    const auto v = mesh.boundary_face_vertices(f);
    const Vec3 centre = (1.0 / 3.0) * (mesh.point(v[0]) + mesh.point(v[1]) + mesh.point(v[2]));
    const Vec3 inward = -1.0 * mesh.boundary_face_normal(f);
    return WallSample{f, exits[i], out.face_thickness[i], out.face_tets_crossed[i], out.face_edges_across[i],
                      centre + (0.5 * out.face_thickness[i]) * inward};
  };
  for (std::size_t i = 0; i < num_faces; ++i) {  // in face order: the same answer for any thread count
    const double a = mesh.boundary_face_area(BoundaryFaceId(static_cast<std::uint32_t>(i)));
    area += a;
    if (!std::isfinite(out.face_thickness[i])) continue;
    if (out.face_edges_across[i] < options.thin_edges_across) thin_area += a, ++out.faces_thin;
    if (!out.thinnest || out.face_thickness[i] < out.thinnest->thickness) out.thinnest = sample(i);
    if (!out.fewest || out.face_edges_across[i] < out.fewest->edges_across) out.fewest = sample(i);
  }
  out.thin_area_fraction = area > 0 ? thin_area / area : 0;
  return out;
}

}  // namespace dualblock
