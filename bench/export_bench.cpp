// Hex mesh export benchmark: one structured block of N^3 hexes (default N = 100, 1M hexes)
// written to each format. Usage: bench_export [N] [FOLDER]   (default FOLDER: the system temp)
// Target (issue 6): 1M hexes generated + written in <= 5 s, so the VTU write well under 1 s.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include "dualblock/io/export_hex_mesh.h"

using namespace dualblock;

namespace {

// One block of n^3 hexes on the unit cube, slightly sheared so that coordinates are not round.
HexMesh cube_block(std::uint32_t n) {
  HexMesh mesh;
  const std::uint32_t m = n + 1;
  const auto id = [m](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return i + m * (j + m * k); };
  mesh.points.reserve(std::size_t(m) * m * m);
  for (std::uint32_t k = 0; k < m; ++k)
    for (std::uint32_t j = 0; j < m; ++j)
      for (std::uint32_t i = 0; i < m; ++i) {
        const double x = double(i) / n, y = double(j) / n, z = double(k) / n;
        mesh.points.push_back({x + 0.1 * y * z, y + 0.05 * std::sin(3 * x), z});
        const int bounds = (i == 0 || i == n) + (j == 0 || j == n) + (k == 0 || k == n);
        mesh.point_on.push_back({static_cast<std::uint8_t>(3 - bounds), 0});
      }
  HexBlockGrid grid;
  grid.cells = {n, n, n};
  grid.nodes.resize(mesh.points.size());
  for (std::uint32_t v = 0; v < grid.nodes.size(); ++v) grid.nodes[v] = v;
  mesh.blocks.push_back(std::move(grid));
  mesh.hexes.reserve(std::size_t(n) * n * n);
  for (std::uint32_t k = 0; k < n; ++k)
    for (std::uint32_t j = 0; j < n; ++j)
      for (std::uint32_t i = 0; i < n; ++i)
        mesh.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                              id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  mesh.hex_block.assign(mesh.hexes.size(), 0);
  // The boundary quads, outward, surface = 2 * axis + side.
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
  const std::uint32_t n = argc > 1 ? static_cast<std::uint32_t>(std::stoul(argv[1])) : 100;
  const std::filesystem::path folder = (argc > 2 ? std::filesystem::path(argv[2]) : std::filesystem::temp_directory_path()) /
                                       ("dualblock-bench-export-" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  const HexMesh mesh = cube_block(n);
  const std::vector<double> sj(mesh.hexes.size(), 1.0);
  std::printf("hexes: %zu  points: %zu  boundary quads: %zu\n", mesh.hexes.size(), mesh.points.size(),
              mesh.boundary.size());
  std::printf("%8s %10s %12s\n", "format", "seconds", "MB");
  int status = 0;
  double vtu_seconds = 0;
  for (const char* ext : {".vtu", ".msh", ".mesh", ".cgns"}) {
    const std::filesystem::path path = folder / (std::string("cube") + ext);
    const auto start = std::chrono::steady_clock::now();
    const Status s = export_hex_mesh(path, {&mesh, &sj, nullptr});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!s) {
      std::fprintf(stderr, "error: %s\n", s.error().message.c_str());
      status = 3;
      continue;
    }
    if (std::string(ext) == ".vtu") vtu_seconds = seconds;
    std::printf("%8s %10.3f %12.1f\n", ext, seconds, std::filesystem::file_size(path) / 1e6);
  }
  std::filesystem::remove_all(folder);
  std::printf("target: VTU write well under 1 s: %s\n", vtu_seconds < 1.0 ? "met" : "MISSED");
  return status;
}
