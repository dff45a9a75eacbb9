#pragma once
// A mesh size that puts enough tets across thin walls: small within h of the rays of the faces whose
// walls are too thin for their tets (mesh/wall_thickness.h; the rays' samples are about h apart),
// growing linearly beyond to the size h.
// gmsh's size callback queries it when the part is meshed again.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "dualblock/core/vec3.h"
#include "dualblock/mesh/tet_mesh.h"
#include "dualblock/mesh/wall_thickness.h"

namespace dualblock {

struct WallSizeOptions {
  double edges_across = 3;  // the size across a thin wall is its thickness / edges_across
  double grading = 0.5;           // growth of the size per unit of distance away from a thin wall
};

class WallSizeField {
 public:
  WallSizeField() = default;
  WallSizeField(double h, double grading, std::vector<Vec3> at, std::vector<double> size);
  // min(h, min_i size_i + grading * max(0, |x - at_i| - h)). Cost: O(samples within reach of x) by a grid.
  double size_at(const Vec3& x) const;
  bool empty() const { return at_.empty(); }
  double smallest() const;  // the smallest size of a sample (h when empty)
  // About how many tets the field adds over meshing at h: 4.7 / s^3 per unit volume, summed at the
  // centroids of the mesh it was made from.
  double estimated_extra_tets() const { return extra_tets_; }

 private:
  friend WallSizeField thin_wall_size_field(const TetMesh&, const WallThickness&, double, double, const WallSizeOptions&);
  double h_ = 0, grading_ = 0, cell_ = 0, extra_tets_ = 0;
  std::vector<Vec3> at_;
  std::vector<double> size_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
  std::uint64_t key(long i, long j, long k) const;
};

// The field for the walls under `thin_edges_across` edge lengths across, sampled at three points
// of each thin face's ray (its start, middle and end), for a mesh whose size is h. Cost: O(#F + #T).
WallSizeField thin_wall_size_field(const TetMesh& mesh, const WallThickness& walls, double thin_edges_across, double h,
                                   const WallSizeOptions& options = {});

}  // namespace dualblock
