#pragma once
// FrameField: one frame per mesh vertex, beside the mesh (ids are VertexId indices).
#include <string>
#include <vector>

#include "dualblock/frame/frame_math.h"

namespace dualblock {

struct FrameField {
  std::vector<Eigen::Quaterniond> rotations;  // #V unit quaternions (axes = columns of the matrix)
  std::vector<SH9> sh;                        // #V, sh[v] = D(rotations[v]) h0
  std::string source;                         // "generated" or "file"

  std::size_t size() const { return rotations.size(); }
  // Column k (0..2) of vertex v's rotation: one of its three axes.
  Eigen::Vector3d axis(std::size_t v, int k) const { return rotations[v].toRotationMatrix().col(k); }
};

}  // namespace dualblock
