#include "dualblock/hex/smooth_hex_mesh.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "dualblock/hex/hex_adjacency.h"
#include "dualblock/hex/hex_quality.h"

namespace dualblock {

namespace {

// Verdict's value, with degenerate hexes ranked below every real one.
double quality(const std::array<Vec3, 8>& c) {
  const double s = verdict_hex_scaled_jacobian(c);
  return s >= kDegenerateScaledJacobian ? -2.0 : s;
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
