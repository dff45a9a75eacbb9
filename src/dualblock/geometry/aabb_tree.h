#pragma once
// AabbTree: a bounding-box hierarchy over primitives given by their boxes, for closest-point
// queries by branch and bound. The primitives themselves stay with the caller.
#include <cstdint>
#include <limits>
#include <vector>

#include "dualblock/core/vec3.h"

namespace dualblock {

struct Aabb {
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()};

  void extend(const Vec3& p);
  void extend(const Aabb& b);
  // Squared distance from p to the box (0 inside).
  double squared_distance(const Vec3& p) const;
};

struct AabbNearest {
  std::uint32_t primitive = std::numeric_limits<std::uint32_t>::max();  // max when the tree is empty
  double squared_distance = std::numeric_limits<double>::infinity();
  Vec3 point{};
};

class AabbTree {
 public:
  AabbTree() = default;
  // boxes: one per primitive (primitive i has box boxes[i]). Split at the median centroid along the
  // longest axis of the centroids' box (ties broken by primitive index), leaves of at most 4.
  // Cost: O(n log n) time, O(n) memory. Deterministic.
  explicit AabbTree(const std::vector<Aabb>& boxes);

  bool empty() const { return nodes_.empty(); }

  // The primitive closest to p. closest(i, p) returns {squared distance, closest point} for
  // primitive i. Equal distances go to the smallest primitive index. Cost: about O(log n).
  template <class Closest>
  AabbNearest nearest(const Vec3& p, Closest&& closest) const;

 private:
  struct Node {
    Aabb box;
    std::uint32_t first = 0;  // leaf: first index into order_; inner: left child (right = left + 1)
    std::uint32_t count = 0;  // leaf: number of primitives; 0 for inner nodes
  };
  void build(const std::vector<Aabb>& boxes);

  std::vector<Node> nodes_;
  std::vector<std::uint32_t> order_;
};

template <class Closest>
AabbNearest AabbTree::nearest(const Vec3& p, Closest&& closest) const {
  AabbNearest best;
  if (nodes_.empty()) return best;
  std::uint32_t stack[128];  // depth is log2(n) + 1 by the median split
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.box.squared_distance(p) > best.squared_distance) continue;
    if (node.count > 0) {
      for (std::uint32_t k = node.first; k < node.first + node.count; ++k) {
        const std::uint32_t i = order_[k];
        const auto [d2, q] = closest(i, p);
        if (d2 < best.squared_distance || (d2 == best.squared_distance && i < best.primitive)) {
          best.primitive = i;
          best.squared_distance = d2;
          best.point = q;
        }
      }
      continue;
    }
    const std::uint32_t left = node.first, right = node.first + 1;
    const double dl = nodes_[left].box.squared_distance(p), dr = nodes_[right].box.squared_distance(p);
    // Push the farther child first so the nearer one is searched first.
    if (dl <= dr) {
      stack[top++] = right;
      stack[top++] = left;
    } else {
      stack[top++] = left;
      stack[top++] = right;
    }
  }
  return best;
}

}  // namespace dualblock
