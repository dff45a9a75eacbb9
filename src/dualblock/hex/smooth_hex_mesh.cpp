#include "dualblock/hex/smooth_hex_mesh.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "dualblock/hex/hex_quality.h"

namespace dualblock {

namespace {

constexpr std::array<std::array<int, 2>, 12> kHexEdges = {
    {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

// Verdict's value, with degenerate hexes ranked below every real one.
double quality(const std::array<Vec3, 8>& c) {
  const double s = verdict_hex_scaled_jacobian(c);
  return s >= kDegenerateScaledJacobian ? -2.0 : s;
}

struct Csr {
  std::vector<std::uint32_t> offsets, items;
  std::size_t size(std::uint32_t v) const { return offsets[v + 1] - offsets[v]; }
  const std::uint32_t* begin(std::uint32_t v) const { return items.data() + offsets[v]; }
  const std::uint32_t* end(std::uint32_t v) const { return items.data() + offsets[v + 1]; }
};

Csr node_hexes(const HexMesh& mesh) {
  Csr c;
  c.offsets.assign(mesh.points.size() + 1, 0);
  for (const auto& h : mesh.hexes)
    for (std::uint32_t v : h) ++c.offsets[v + 1];
  for (std::size_t i = 1; i < c.offsets.size(); ++i) c.offsets[i] += c.offsets[i - 1];
  c.items.resize(c.offsets.back());
  std::vector<std::uint32_t> fill(c.offsets.begin(), c.offsets.end() - 1);
  for (std::uint32_t h = 0; h < mesh.hexes.size(); ++h)
    for (std::uint32_t v : mesh.hexes[h]) c.items[fill[v]++] = h;  // hexes ascending per node
  return c;
}

Csr node_neighbours(const HexMesh& mesh, const Csr& hexes_of) {
  Csr c;
  c.offsets.assign(mesh.points.size() + 1, 0);
  std::vector<std::uint32_t> scratch;
  for (std::uint32_t v = 0; v < mesh.points.size(); ++v) {
    scratch.clear();
    for (const std::uint32_t* h = hexes_of.begin(v); h != hexes_of.end(v); ++h) {
      const auto& hex = mesh.hexes[*h];
      for (const auto& e : kHexEdges) {
        if (hex[e[0]] == v) scratch.push_back(hex[e[1]]);
        if (hex[e[1]] == v) scratch.push_back(hex[e[0]]);
      }
    }
    std::sort(scratch.begin(), scratch.end());
    scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
    c.items.insert(c.items.end(), scratch.begin(), scratch.end());
    c.offsets[v + 1] = static_cast<std::uint32_t>(c.items.size());
  }
  return c;
}

// Greedy colouring in index order: nodes sharing a hex get different colours.
std::vector<std::vector<std::uint32_t>> colour_classes(const HexMesh& mesh, const Csr& hexes_of,
                                                       const std::vector<char>& movable) {
  std::vector<std::uint32_t> colour(mesh.points.size(), UINT32_MAX);
  std::vector<std::vector<std::uint32_t>> classes;
  std::vector<std::uint32_t> used_by;  // colour -> last node that saw it taken
  for (std::uint32_t v = 0; v < mesh.points.size(); ++v) {
    if (!movable[v]) continue;
    for (const std::uint32_t* h = hexes_of.begin(v); h != hexes_of.end(v); ++h)
      for (std::uint32_t w : mesh.hexes[*h])
        if (colour[w] != UINT32_MAX) used_by[colour[w]] = v;
    std::uint32_t c = 0;
    while (c < used_by.size() && used_by[c] == v) ++c;
    if (c == used_by.size()) {
      used_by.push_back(UINT32_MAX);
      classes.emplace_back();
    }
    colour[v] = c;
    classes[c].push_back(v);
  }
  return classes;
}

}  // namespace

Expected<SmoothReport> smooth_hex_mesh(HexMesh& mesh, const BoundaryProjector& projector, const SmoothOptions& options,
                                       const Callbacks& callbacks) {
  if (options.passes < 0) return Error{ErrorKind::usage, fmt::format("hex smoothing: passes must be >= 0, not {}", options.passes)};
  if (mesh.point_on.size() != mesh.points.size())
    return internal_error(fmt::format("hex smoothing: {} classifications for {} points", mesh.point_on.size(), mesh.points.size()));
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h)
    for (std::uint32_t v : mesh.hexes[h])
      if (v >= mesh.points.size()) return internal_error(fmt::format("hex smoothing: hex {} refers to missing point {}", h, v));
  const GeometryModel& geometry = projector.geometry();
  for (std::size_t v = 0; v < mesh.points.size(); ++v) {
    const Classification& c = mesh.point_on[v];
    if ((c.dim == 1 && c.id >= geometry.curves.size()) || (c.dim == 2 && c.id >= geometry.surfaces.size()) || c.dim > 3)
      return internal_error(fmt::format("hex smoothing: point {} is classified on a missing entity", v));
  }

  SmoothReport report;
  std::vector<double> current(mesh.hexes.size());
  auto corners_of = [&](std::uint32_t h) {
    std::array<Vec3, 8> c;
    for (int k = 0; k < 8; ++k) c[k] = mesh.points[mesh.hexes[h][k]];
    return c;
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.hexes.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t h = r.begin(); h < r.end(); ++h) current[h] = quality(corners_of(static_cast<std::uint32_t>(h)));
  });
  const std::vector<double> floor = current;  // no hex may end below its starting quality
  auto min_real = [](const std::vector<double>& q) {
    double m = std::numeric_limits<double>::infinity();
    for (double s : q)
      if (s > -2.0) m = std::min(m, s);
    return std::isfinite(m) ? m : 0.0;
  };
  report.min_scaled_jacobian_before = min_real(current);
  if (options.passes == 0 || mesh.hexes.empty()) {
    report.min_scaled_jacobian_after = report.min_scaled_jacobian_before;
    return report;
  }

  const Csr hexes_of = node_hexes(mesh);
  const Csr neighbours = node_neighbours(mesh, hexes_of);
  std::vector<char> movable(mesh.points.size(), 0);
  for (std::size_t v = 0; v < mesh.points.size(); ++v) movable[v] = mesh.point_on[v].dim != 0 && hexes_of.size(v) > 0;
  const auto classes = colour_classes(mesh, hexes_of, movable);

  // Which neighbours pull a node: all for volume nodes; for a surface node those on the same
  // surface or on curves and vertices; for a curve node those on the same curve or on vertices.
  auto pulls = [&](const Classification& self, const Classification& other) {
    if (self.dim == 3) return true;
    if (other.dim < self.dim) return true;
    return other.dim == self.dim && other.id == self.id;
  };

  for (int pass = 0; pass < options.passes; ++pass) {
    std::atomic<std::size_t> moves{0}, rejected{0};
    for (const auto& nodes : classes) {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nodes.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
        std::size_t local_moves = 0, local_rejected = 0;
        std::vector<double> trial;
        for (std::size_t idx = r.begin(); idx < r.end(); ++idx) {
          const std::uint32_t v = nodes[idx];
          const Classification on = mesh.point_on[v];
          const Vec3 old = mesh.points[v];
          Vec3 sum{0, 0, 0};
          double spacing = 0;
          int count = 0;
          for (const std::uint32_t* w = neighbours.begin(v); w != neighbours.end(v); ++w) {
            if (!pulls(on, mesh.point_on[*w])) continue;
            sum = sum + mesh.points[*w];
            spacing += norm(mesh.points[*w] - old);
            ++count;
          }
          if (count == 0) continue;
          const Vec3 target = (1.0 / count) * sum;
          spacing /= count;
          if (norm(target - old) <= options.min_move * spacing) continue;
          double worst_before = std::numeric_limits<double>::infinity();
          for (const std::uint32_t* h = hexes_of.begin(v); h != hexes_of.end(v); ++h) worst_before = std::min(worst_before, current[*h]);
          bool accepted = false;
          for (double step : {1.0, 0.5}) {
            Vec3 p = old + step * (target - old);
            if (on.dim == 1) {
              const ProjectionResult pr = projector.project_on_curve(CurveId(on.id), p);
              if (!std::isfinite(pr.distance)) break;
              p = pr.point;
            } else if (on.dim == 2) {
              const ProjectionResult pr = projector.project_on_surface(SurfaceId(on.id), p);
              if (!std::isfinite(pr.distance)) break;
              p = pr.point;
            }
            // Safe: nodes of one colour share no hex, so no other task reads or writes these.
            mesh.points[v] = p;
            trial.clear();
            bool ok = true;
            double worst_after = std::numeric_limits<double>::infinity();
            for (const std::uint32_t* h = hexes_of.begin(v); h != hexes_of.end(v) && ok; ++h) {
              const double q = quality(corners_of(*h));
              ok = q >= floor[*h];
              worst_after = std::min(worst_after, q);
              trial.push_back(q);
            }
            if (ok && worst_after >= worst_before) {
              std::size_t t = 0;
              for (const std::uint32_t* h = hexes_of.begin(v); h != hexes_of.end(v); ++h) current[*h] = trial[t++];
              accepted = true;
              break;
            }
            mesh.points[v] = old;
          }
          if (accepted)
            ++local_moves;
          else
            ++local_rejected;
        }
        moves += local_moves;
        rejected += local_rejected;
      });
    }
    ++report.passes;
    report.moves += moves;
    report.rejected += rejected;
    callbacks.report_progress("hex: smoothing", double(pass + 1) / options.passes);
    if (moves == 0) break;
  }
  report.min_scaled_jacobian_after = min_real(current);
  return report;
}

}  // namespace dualblock
