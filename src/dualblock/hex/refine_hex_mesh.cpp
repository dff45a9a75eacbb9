#include "dualblock/hex/refine_hex_mesh.h"

#include <atomic>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace dualblock {

namespace {

// The coarse grid points along one axis that interpolate fine index i of n cells (coarse: m cells).
struct AxisWeights {
  std::array<std::uint32_t, 4> index{};
  std::array<double, 4> weight{};
  int count = 0;
  void add(std::uint32_t i, double w) {
    if (w != 0) index[count] = i, weight[count++] = w;
  }
};

AxisWeights axis_weights(std::uint32_t i, std::uint32_t n, std::uint32_t m, bool smooth) {
  AxisWeights w;
  // Integer arithmetic for the cell, so fine nodes on a coarse grid plane (block faces included)
  // take exactly that plane's points.
  const std::uint64_t im = std::uint64_t(i) * m;
  const auto c = static_cast<std::uint32_t>(im / n);
  const std::uint64_t rem = im % n;
  if (rem == 0) {
    w.add(c, 1.0);
    return w;
  }
  const double t = double(rem) / double(n);
  if (!smooth) {
    w.add(c, 1 - t), w.add(c + 1, t);
    return w;
  }
  // Catmull-Rom on points c-1, c, c+1, c+2; past the grid's ends, ghost points extrapolated
  // linearly (P(-1) = 2 P(0) - P(1)), so linear data stay linear and one cell is plain linear.
  const double t2 = t * t, t3 = t2 * t;
  double wm = 0.5 * (-t3 + 2 * t2 - t), w0 = 0.5 * (3 * t3 - 5 * t2 + 2), w1 = 0.5 * (-3 * t3 + 4 * t2 + t),
         w2 = 0.5 * (t3 - t2);
  if (c == 0) w0 += 2 * wm, w1 -= wm, wm = 0;
  if (c + 1 == m) w1 += 2 * w2, w0 -= w2, w2 = 0;
  if (wm != 0) w.add(c - 1, wm);
  w.add(c, w0), w.add(c + 1, w1);
  if (w2 != 0) w.add(c + 2, w2);
  return w;
}

// Grid point (i, j, k) of a block grid.
std::uint32_t grid_node(const HexBlockGrid& g, std::uint32_t i, std::uint32_t j, std::uint32_t k) {
  return g.nodes[i + std::size_t(g.cells[0] + 1) * (j + std::size_t(g.cells[1] + 1) * k)];
}

// The boolean sum of linear interpolations along the axes where (i, j, k) is inside the block
// (transfinite interpolation over the sub-box they span) of the values `d` on that box's boundary.
Vec3 transfinite(const HexBlockGrid& g, const std::array<std::uint32_t, 3>& at, const std::vector<Vec3>& d) {
  std::array<int, 3> free{};
  int nfree = 0;
  for (int a = 0; a < 3; ++a)
    if (at[a] > 0 && at[a] < g.cells[a]) free[nfree++] = a;
  Vec3 sum{0, 0, 0};
  for (int subset = 1; subset < (1 << nfree); ++subset) {
    const int size = __builtin_popcount(subset);
    const double sign = size % 2 ? 1.0 : -1.0;
    for (int ends = 0; ends < (1 << size); ++ends) {
      std::array<std::uint32_t, 3> p = at;
      double w = sign;
      for (int s = 0, bit = 0; s < nfree; ++s) {
        if (!(subset >> s & 1)) continue;
        const int a = free[s];
        const double u = double(at[a]) / g.cells[a];
        const bool end = ends >> bit++ & 1;
        p[a] = end ? g.cells[a] : 0;
        w *= end ? u : 1 - u;
      }
      sum = sum + w * d[grid_node(g, p[0], p[1], p[2])];
    }
  }
  return sum;
}

// Distinct entity ids, at most 8 (the corners of a coarse hex).
struct Candidates {
  std::array<std::uint32_t, 8> ids{};
  int count = 0;
  void add(std::uint32_t id) {
    for (int i = 0; i < count; ++i)
      if (ids[i] == id) return;
    if (count < 8) ids[count++] = id;
  }
};

// Projects p on the nearest of the curves (dim 1) or surfaces (dim 2) and names it in `on`. As the
// generator: a surface extends past its trimmed face, so the surface of the nearest boundary face
// wins when it is one of them.
bool project_on_nearest(const BoundaryProjector& projector, int dim, const Candidates& near, Vec3& p, Classification& on) {
  if (dim == 2 && near.count > 1) {
    const BoundaryProjectionResult r = projector.project_on_boundary(p);
    for (int i = 0; i < near.count; ++i)
      if (std::isfinite(r.distance) && r.surface.value == near.ids[i]) {
        p = r.point, on = Classification{2, r.surface.value};
        return true;
      }
  }
  double best = std::numeric_limits<double>::infinity();
  Vec3 point = p;
  for (int i = 0; i < near.count; ++i) {
    const ProjectionResult r =
        dim == 1 ? projector.project_on_curve(CurveId(near.ids[i]), p) : projector.project_on_surface(SurfaceId(near.ids[i]), p);
    if (std::isfinite(r.distance) && r.distance < best) best = r.distance, point = r.point, on = Classification{static_cast<std::uint8_t>(dim), near.ids[i]};
  }
  p = point;
  return std::isfinite(best);
}

Status check_match(const HexMesh& coarse, const HexMesh& fine) {
  if (coarse.blocks.size() != fine.blocks.size())
    return internal_error(fmt::format("hex refinement: {} coarse blocks for {} fine ones", coarse.blocks.size(), fine.blocks.size()));
  for (std::size_t b = 0; b < fine.blocks.size(); ++b) {
    const HexBlockGrid &c = coarse.blocks[b], &f = fine.blocks[b];
    for (int a = 0; a < 3; ++a)
      if (c.cells[a] < 1 || c.cells[a] > f.cells[a])
        return internal_error(fmt::format("hex refinement: block {} has {} coarse cells along axis {} for {} fine", b, c.cells[a], a, f.cells[a]));
    for (std::uint32_t corner = 0; corner < 8; ++corner) {
      const std::uint32_t i = corner & 1, j = corner >> 1 & 1, k = corner >> 2 & 1;
      const std::uint32_t cv = grid_node(c, i * c.cells[0], j * c.cells[1], k * c.cells[2]);
      const std::uint32_t fv = grid_node(f, i * f.cells[0], j * f.cells[1], k * f.cells[2]);
      if (cv != fv || cv >= coarse.points.size() || fv >= fine.points.size())
        return internal_error(fmt::format("hex refinement: block {} has other corner nodes in the coarse mesh", b));
    }
  }
  return Ok{};
}

}  // namespace

Status refine_from_coarse(const HexMesh& coarse, const BoundaryProjector& projector, HexMesh& fine, const RefineOptions& options) {
  if (auto ok = check_match(coarse, fine); !ok) return ok;
  const std::size_t nb = fine.blocks.size();
  // Owner: the first block holding a node places it.
  std::vector<std::uint32_t> owner(fine.points.size(), UINT32_MAX);
  for (std::uint32_t b = 0; b < nb; ++b)
    for (std::uint32_t v : fine.blocks[b].nodes)
      if (owner[v] == UINT32_MAX) owner[v] = b;
  std::vector<Vec3> d(fine.points.size(), Vec3{0, 0, 0});  // placed minus interpolated
  std::atomic<std::uint32_t> failed_node{UINT32_MAX};
  // Level: how many grid coordinates lie strictly inside the block (0 corner, 1 edge, 2 face, 3 interior).
  // Level 0 places the interpolation; then each level projects and carries the displacement inward.
  for (int level = 0; level <= 3; ++level) {
    tbb::parallel_for(std::size_t(0), nb, [&](std::size_t b) {
      const HexBlockGrid& g = fine.blocks[b];
      const HexBlockGrid& cg = coarse.blocks[b];
      tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, g.cells[2] + 1), [&](const tbb::blocked_range<std::uint32_t>& r) {
        for (std::uint32_t k = r.begin(); k < r.end(); ++k)
          for (std::uint32_t j = 0; j <= g.cells[1]; ++j)
            for (std::uint32_t i = 0; i <= g.cells[0]; ++i) {
              const std::uint32_t v = grid_node(g, i, j, k);
              if (owner[v] != b) continue;
              const std::array<std::uint32_t, 3> at{i, j, k};
              int inside = 0;
              for (int a = 0; a < 3; ++a) inside += at[a] > 0 && at[a] < g.cells[a];
              if (inside != level) continue;
              const AxisWeights wi = axis_weights(i, g.cells[0], cg.cells[0], options.smooth);
              const AxisWeights wj = axis_weights(j, g.cells[1], cg.cells[1], options.smooth);
              const AxisWeights wk = axis_weights(k, g.cells[2], cg.cells[2], options.smooth);
              Vec3 x{0, 0, 0};
              for (int c = 0; c < wk.count; ++c)
                for (int bq = 0; bq < wj.count; ++bq)
                  for (int a = 0; a < wi.count; ++a)
                    x = x + (wi.weight[a] * wj.weight[bq] * wk.weight[c]) *
                                coarse.points[grid_node(cg, wi.index[a], wj.index[bq], wk.index[c])];
              Vec3 p = level == 0 ? x : x + transfinite(g, at, d);
              const Classification on = fine.point_on[v];
              if (on.dim == 1 || on.dim == 2) {
                // A block edge or face across several curves or surfaces: the node takes the nearest
                // of those its coarse points inside the same edge or face lie on.
                Candidates near;
                near.add(on.id);
                for (int c = 0; c < wk.count; ++c)
                  for (int bq = 0; bq < wj.count; ++bq)
                    for (int a = 0; a < wi.count; ++a) {
                      const std::array<std::uint32_t, 3> cat{wi.index[a], wj.index[bq], wk.index[c]};
                      int coarse_inside = 0;
                      for (int ax = 0; ax < 3; ++ax) coarse_inside += cat[ax] > 0 && cat[ax] < cg.cells[ax];
                      const Classification& cc = coarse.point_on[grid_node(cg, cat[0], cat[1], cat[2])];
                      if (coarse_inside == level && cc.dim == on.dim) near.add(cc.id);
                    }
                if (!project_on_nearest(projector, on.dim, near, p, fine.point_on[v])) {
                  // The lowest such node, whichever thread finds it.
                  std::uint32_t seen = failed_node.load();
                  while (v < seen && !failed_node.compare_exchange_weak(seen, v)) {
                  }
                  continue;
                }
              }  // a node on a vertex is a block corner: the coarse mesh's, which nothing moved
              fine.points[v] = p;
              d[v] = p - x;
            }
      });
    });
    if (failed_node != UINT32_MAX)
      return input_error(fmt::format("hex refinement: node {} cannot be projected on its {} {}", failed_node.load(),
                                     fine.point_on[failed_node].dim == 1 ? "curve" : "surface", fine.point_on[failed_node].id));
  }
  return Ok{};
}

}  // namespace dualblock
