#include "dualblock/mesh/wall_size_field.h"

#include <algorithm>
#include <cmath>

namespace dualblock {

WallSizeField::WallSizeField(double h, double grading, std::vector<Vec3> at, std::vector<double> size)
    : h_(h), grading_(grading), at_(std::move(at)), size_(std::move(size)) {
  if (at_.empty() || !(h_ > 0) || !(grading_ > 0)) return;
  // A sample reaches at most plateau + (h - size) / grading: cells of that reach need only the 27
  // around x.
  const double smallest_size = *std::min_element(size_.begin(), size_.end());
  cell_ = std::max(h_ + (h_ - smallest_size) / grading_, 1e-12 * h_);
  for (std::uint32_t i = 0; i < at_.size(); ++i) {
    const Vec3& p = at_[i];
    grid_[key(std::lround(std::floor(p[0] / cell_)), std::lround(std::floor(p[1] / cell_)), std::lround(std::floor(p[2] / cell_)))]
        .push_back(i);
  }
}

std::uint64_t WallSizeField::key(long i, long j, long k) const {
  const auto u = [](long v) { return static_cast<std::uint64_t>(v + (1L << 20)) & ((1ULL << 21) - 1); };
  return (u(i) << 42) | (u(j) << 21) | u(k);
}

double WallSizeField::size_at(const Vec3& x) const {
  double size = h_;
  if (at_.empty()) return size;
  const long ci = std::lround(std::floor(x[0] / cell_)), cj = std::lround(std::floor(x[1] / cell_)),
             ck = std::lround(std::floor(x[2] / cell_));
  for (long i = ci - 1; i <= ci + 1; ++i)
    for (long j = cj - 1; j <= cj + 1; ++j)
      for (long k = ck - 1; k <= ck + 1; ++k) {
        const auto it = grid_.find(key(i, j, k));
        if (it == grid_.end()) continue;
        for (std::uint32_t s : it->second)
          size = std::min(size, size_[s] + grading_ * std::max(0.0, norm(x - at_[s]) - h_));
      }
  return size;
}

double WallSizeField::smallest() const { return size_.empty() ? h_ : *std::min_element(size_.begin(), size_.end()); }

WallSizeField thin_wall_size_field(const TetMesh& mesh, const WallThickness& walls, double thin_edges_across, double h,
                                   const WallSizeOptions& options) {
  std::vector<Vec3> at;
  std::vector<double> size;
  double extra = 0;
  for (std::uint32_t i = 0; i < mesh.num_boundary_faces(); ++i) {
    const double t = walls.face_thickness[i];
    if (!std::isfinite(t) || !(walls.face_edges_across[i] < thin_edges_across)) continue;
    const double s = std::min(h, t / options.edges_across);
    if (!(s > 0) || s >= h) continue;
    const BoundaryFaceId f(i);
    const auto v = mesh.boundary_face_vertices(f);
    const Vec3 centre = (1.0 / 3.0) * (mesh.point(v[0]) + mesh.point(v[1]) + mesh.point(v[2]));
    const Vec3 inward = -1.0 * mesh.boundary_face_normal(f);
    for (double along : {0.0, 0.5, 1.0}) {
      at.push_back(centre + (along * t) * inward);
      size.push_back(s);
    }
  }
  WallSizeField field(h, options.grading, std::move(at), std::move(size));
  if (field.empty()) return field;
  // The tets it adds: gmsh's Delaunay gives about 4.7 / size^3 tets per unit volume; summed over the
  // current tets at their centroids.
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
    const double s = field.size_at(mesh.tet_centroid(TetId(t)));
    if (s < h) extra += 4.7 * mesh.tet_volume(TetId(t)) * (1 / (s * s * s) - 1 / (h * h * h));
  }
  field.extra_tets_ = extra;
  return field;
}

}  // namespace dualblock
