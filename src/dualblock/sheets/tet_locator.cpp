// Point location over a tet mesh: a bounding-volume tree (median splits on centroids, leaves of at
// most 4 tets), a barycentric test in the leaves, and a best-first nearest-tet search for outside points.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

#include "dualblock/sheets/dual_sheet.h"

namespace dualblock {
namespace {

constexpr std::size_t kLeafSize = 4;

double box_distance2(const std::array<double, 6>& b, const Vec3& p) {
  double d = 0;
  for (int k = 0; k < 3; ++k) {
    const double e = std::max({b[k] - p[k], 0.0, p[k] - b[k + 3]});
    d += e * e;
  }
  return d;
}

// Squared distance from p to triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
double triangle_distance2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  auto dist2 = [&](const Vec3& q) { const Vec3 r = p - q; return dot(r, r); };
  if (d1 <= 0 && d2 <= 0) return dist2(a);
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return dist2(b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return dist2(a + (d1 / (d1 - d3)) * ab);
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return dist2(c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return dist2(a + (d2 / (d2 - d6)) * ac);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return dist2(b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b));
  const double denom = 1 / (va + vb + vc);
  return dist2(a + (vb * denom) * ab + (vc * denom) * ac);
}


}  // namespace

TetLocator::TetLocator(const TetMesh& mesh) : mesh_(&mesh) {
  const std::size_t n = mesh.num_tets();
  tolerance_ = 1e-10;
  std::vector<std::array<double, 6>> tet_box(n);
  std::vector<Vec3> centre(n);
  for (std::size_t t = 0; t < n; ++t) {
    std::array<double, 6> b{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
    for (int i = 0; i < 4; ++i) {
      const Vec3& p = mesh.point(mesh.tet_vertex(TetId(static_cast<std::uint32_t>(t)), i));
      for (int k = 0; k < 3; ++k) b[k] = std::min(b[k], p[k]), b[k + 3] = std::max(b[k + 3], p[k]);
    }
    tet_box[t] = b;
    centre[t] = mesh.tet_centroid(TetId(static_cast<std::uint32_t>(t)));
  }
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0u);
  if (n == 0) return;
  boxes_.reserve(2 * n / kLeafSize + 2);
  nodes_.reserve(3 * (2 * n / kLeafSize + 2));
  // Iterative build: (range of order_, node to fill).
  struct Task {
    std::size_t begin, end, node;
  };
  std::vector<Task> stack;
  auto new_node = [&] {
    boxes_.push_back({});
    nodes_.insert(nodes_.end(), {0u, 0u, 0u});
    return boxes_.size() - 1;
  };
  stack.push_back({0, n, new_node()});
  while (!stack.empty()) {
    const Task task = stack.back();
    stack.pop_back();
    std::array<double, 6> b{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
    std::array<double, 6> cb{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
    for (std::size_t i = task.begin; i < task.end; ++i) {
      const auto& tb = tet_box[order_[i]];
      const Vec3& c = centre[order_[i]];
      for (int k = 0; k < 3; ++k) {
        b[k] = std::min(b[k], tb[k]), b[k + 3] = std::max(b[k + 3], tb[k + 3]);
        cb[k] = std::min(cb[k], c[k]), cb[k + 3] = std::max(cb[k + 3], c[k]);
      }
    }
    boxes_[task.node] = b;
    if (task.end - task.begin <= kLeafSize) {
      nodes_[3 * task.node] = static_cast<std::uint32_t>(task.begin);
      nodes_[3 * task.node + 1] = static_cast<std::uint32_t>(task.end);
      continue;
    }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (cb[k + 3] - cb[k] > cb[axis + 3] - cb[axis]) axis = k;
    const std::size_t mid = (task.begin + task.end) / 2;
    std::nth_element(order_.begin() + static_cast<std::ptrdiff_t>(task.begin),
                     order_.begin() + static_cast<std::ptrdiff_t>(mid), order_.begin() + static_cast<std::ptrdiff_t>(task.end),
                     [&](std::uint32_t a, std::uint32_t c) {
                       return centre[a][axis] != centre[c][axis] ? centre[a][axis] < centre[c][axis] : a < c;
                     });
    // Children are allocated together: right = left + 1. An inner node has begin == end == 0.
    const std::size_t left = new_node();
    const std::size_t right = new_node();
    nodes_[3 * task.node + 2] = static_cast<std::uint32_t>(left);
    stack.push_back({mid, task.end, right});
    stack.push_back({task.begin, mid, left});
  }
}

TetLocator::Hit TetLocator::containing(const Vec3& p) const {
  Hit best;
  if (boxes_.empty()) return best;
  const auto& bb = mesh_->bounding_box();
  const double slack = 1e-9 * std::sqrt((bb[3] - bb[0]) * (bb[3] - bb[0]) + (bb[4] - bb[1]) * (bb[4] - bb[1]) +
                                        (bb[5] - bb[2]) * (bb[5] - bb[2]));
  std::uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const std::uint32_t node = stack[--top];
    const auto& b = boxes_[node];
    if (p[0] < b[0] - slack || p[1] < b[1] - slack || p[2] < b[2] - slack || p[0] > b[3] + slack ||
        p[1] > b[4] + slack || p[2] > b[5] + slack)
      continue;
    const std::uint32_t begin = nodes_[3 * node], end = nodes_[3 * node + 1];
    if (begin == end) {
      const std::uint32_t left = nodes_[3 * node + 2];
      if (top + 2 <= 128) stack[top++] = left + 1, stack[top++] = left;
      continue;
    }
    for (std::uint32_t i = begin; i < end; ++i) {
      const TetId t(order_[i]);
      const double m = min_barycentric(*mesh_, t, p);
      if (m > best.min_barycentric || (m == best.min_barycentric && t < best.tet)) best = {t, m};
    }
  }
  return best;
}

TetId TetLocator::nearest(const Vec3& p) const {
  if (boxes_.empty()) return TetId();
  using Entry = std::pair<double, std::uint32_t>;  // (box distance^2, node)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  heap.push({box_distance2(boxes_[0], p), 0});
  TetId best;
  double best_d = 1e300;
  while (!heap.empty()) {
    const auto [d, node] = heap.top();
    heap.pop();
    if (d > best_d) break;
    const std::uint32_t begin = nodes_[3 * node], end = nodes_[3 * node + 1];
    if (begin == end) {
      const std::uint32_t left = nodes_[3 * node + 2];
      heap.push({box_distance2(boxes_[left], p), left});
      heap.push({box_distance2(boxes_[left + 1], p), left + 1});
      continue;
    }
    for (std::uint32_t i = begin; i < end; ++i) {
      const TetId t(order_[i]);
      double dt = 0;
      if (min_barycentric(*mesh_, t, p) < 0) {
        dt = 1e300;
        for (int f = 0; f < 4; ++f) {
          const auto fv = mesh_->tet_face_vertices(t, f);
          dt = std::min(dt, triangle_distance2(p, mesh_->point(fv[0]), mesh_->point(fv[1]), mesh_->point(fv[2])));
        }
      }
      if (dt < best_d || (dt == best_d && t < best)) best_d = dt, best = t;
    }
  }
  return best;
}

bool TetLocator::inside(const Vec3& p) const { return containing(p).min_barycentric >= -tolerance_; }

TetId TetLocator::locate(const Vec3& p) const {
  const Hit hit = containing(p);
  if (hit.tet.valid() && hit.min_barycentric >= -tolerance_) return hit.tet;
  return nearest(p);
}

}  // namespace dualblock
