#include "dualblock/geometry/aabb_tree.h"

#include <algorithm>
#include <cassert>
#include <numeric>

namespace dualblock {

void Aabb::extend(const Vec3& p) {
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::min(lo[k], p[k]);
    hi[k] = std::max(hi[k], p[k]);
  }
}

void Aabb::extend(const Aabb& b) {
  extend(b.lo);
  extend(b.hi);
}

double Aabb::squared_distance(const Vec3& p) const {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double d = p[k] < lo[k] ? lo[k] - p[k] : (p[k] > hi[k] ? p[k] - hi[k] : 0.0);
    d2 += d * d;
  }
  return d2;
}

AabbTree::AabbTree(const std::vector<Aabb>& boxes) { build(boxes); }

void AabbTree::build(const std::vector<Aabb>& boxes) {
  constexpr std::uint32_t kLeafSize = 4;
  if (boxes.empty()) return;
  std::vector<Vec3> centroids(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) centroids[i] = 0.5 * (boxes[i].lo + boxes[i].hi);
  order_.resize(boxes.size());
  std::iota(order_.begin(), order_.end(), 0u);
  nodes_.reserve(2 * boxes.size());
  nodes_.emplace_back();

  struct Task {
    std::uint32_t node, begin, end;
  };
  std::vector<Task> tasks{{0, 0, static_cast<std::uint32_t>(boxes.size())}};
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    Aabb box, centroid_box;
    for (std::uint32_t k = task.begin; k < task.end; ++k) {
      box.extend(boxes[order_[k]]);
      centroid_box.extend(centroids[order_[k]]);
    }
    nodes_[task.node].box = box;
    const std::uint32_t n = task.end - task.begin;
    if (n <= kLeafSize) {
      nodes_[task.node].first = task.begin;
      nodes_[task.node].count = n;
      continue;
    }
    int axis = 0;
    const Vec3 extent = centroid_box.hi - centroid_box.lo;
    if (extent[1] > extent[axis]) axis = 1;
    if (extent[2] > extent[axis]) axis = 2;
    const std::uint32_t mid = task.begin + n / 2;
    std::nth_element(order_.begin() + task.begin, order_.begin() + mid, order_.begin() + task.end,
                     [&](std::uint32_t a, std::uint32_t b) {
                       if (centroids[a][axis] != centroids[b][axis]) return centroids[a][axis] < centroids[b][axis];
                       return a < b;
                     });
    const auto left = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[task.node].first = left;
    nodes_[task.node].count = 0;
    tasks.push_back({left + 1, mid, task.end});
    tasks.push_back({left, task.begin, mid});
  }
  assert(nodes_.size() < 2 * boxes.size());
}

}  // namespace dualblock
