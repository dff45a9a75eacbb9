// report.html pictures: the hex mesh picture (both views, every boundary quad) of one block of N^3
// hexes, N = 47 by default (103,823 hexes, 13,254 boundary quads). Usage: bench_report [N]
// Target (issue 22): <= 1 s for 100k hexes.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "dualblock/hex/hex_quality.h"
#include "dualblock/session/report_pictures.h"

using namespace dualblock;

namespace {

HexMesh cube_block(std::uint32_t n) {
  HexMesh mesh;
  const std::uint32_t m = n + 1;
  const auto id = [m](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return i + m * (j + m * k); };
  for (std::uint32_t k = 0; k < m; ++k)
    for (std::uint32_t j = 0; j < m; ++j)
      for (std::uint32_t i = 0; i < m; ++i) {
        const double x = double(i) / n, y = double(j) / n, z = double(k) / n;
        mesh.points.push_back({x + 0.3 * y * z, y + 0.05 * std::sin(3 * x), z});
      }
  for (std::uint32_t k = 0; k < n; ++k)
    for (std::uint32_t j = 0; j < n; ++j)
      for (std::uint32_t i = 0; i < n; ++i)
        mesh.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                              id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  mesh.hex_block.assign(mesh.hexes.size(), 0);
  const auto hex = [n](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return i + n * (j + n * k); };
  for (std::uint32_t a = 0; a < n; ++a)
    for (std::uint32_t b = 0; b < n; ++b) {
      mesh.boundary.push_back({{id(0, a, b), id(0, a, b + 1), id(0, a + 1, b + 1), id(0, a + 1, b)}, hex(0, a, b), SurfaceId(0)});
      mesh.boundary.push_back({{id(n, a, b), id(n, a + 1, b), id(n, a + 1, b + 1), id(n, a, b + 1)}, hex(n - 1, a, b), SurfaceId(1)});
      mesh.boundary.push_back({{id(a, 0, b), id(a + 1, 0, b), id(a + 1, 0, b + 1), id(a, 0, b + 1)}, hex(a, 0, b), SurfaceId(2)});
      mesh.boundary.push_back({{id(a, n, b), id(a, n, b + 1), id(a + 1, n, b + 1), id(a + 1, n, b)}, hex(a, n - 1, b), SurfaceId(3)});
      mesh.boundary.push_back({{id(a, b, 0), id(a, b + 1, 0), id(a + 1, b + 1, 0), id(a + 1, b, 0)}, hex(a, b, 0), SurfaceId(4)});
      mesh.boundary.push_back({{id(a, b, n), id(a + 1, b, n), id(a + 1, b + 1, n), id(a, b + 1, n)}, hex(a, b, n - 1), SurfaceId(5)});
    }
  return mesh;
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint32_t n = argc > 1 ? static_cast<std::uint32_t>(std::atoi(argv[1])) : 47;
  const HexMesh mesh = cube_block(n);
  std::vector<double> sj;
  for (const auto& h : mesh.hexes) {
    std::array<Vec3, 8> p;
    for (int k = 0; k < 8; ++k) p[k] = mesh.points[h[k]];
    sj.push_back(verdict_hex_scaled_jacobian(p));
  }
  double best = 1e30;
  Picture picture;
  for (int run = 0; run < 3; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    picture = draw_hex_picture(mesh, sj);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("hex picture: %zu hexes, %zu boundary quads, %zu polygons, %.1f MB of SVG, %.3f s (best of 3)\n",
              mesh.hexes.size(), mesh.boundary.size(), picture.polygons, picture.svg.size() / 1e6, best);
  return 0;
}
