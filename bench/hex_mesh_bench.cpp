// Hex meshing benchmark (issue 6, "Meshing"): generation time and hexes/s for about 1M hexes.
// Usage: bench_hex [JOURNAL] [CELLS]   (default: tests/e2e/cube_6_sheets.jsonl, 8 blocks, 50 cells
// per block edge = 1,000,000 hexes). The journal runs through a Session (CAD projection as the
// CLI would use it); its own time is not counted.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "dualblock/hex/generate_hex_mesh.h"
#include "dualblock/hex/hex_quality.h"
#include "dualblock/io/export_hex_mesh.h"
#include "dualblock/session/session.h"

using namespace dualblock;

namespace {
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

int main(int argc, char** argv) {
  std::string journal = std::string(DUALBLOCK_SOURCE_DIR) + "/tests/e2e/cube_6_sheets.jsonl";
  std::uint32_t cells = 50;
  if (argc > 1) journal = argv[1];
  if (argc > 2) cells = static_cast<std::uint32_t>(std::stoul(argv[2]));

  Session session;
  const JournalRunResult run = run_journal(session, journal);
  if (!run.status.ok() || session.blocks() == nullptr) {
    std::fprintf(stderr, "error: %s\n", run.status.ok() ? "the journal made no blocks" : run.status.error().message.c_str());
    return 3;
  }
  const Model& model = *session.model();
  const BlockStructure& blocks = session.blocks()->blocks;
  const BoundaryProjector projector(model.mesh, model.geometry);
  std::printf("journal: %s (%zu tets, %zu blocks, cad %s)\n", journal.c_str(), model.mesh.num_tets(), blocks.blocks.size(),
              model.geometry.cad ? "yes" : "no");

  HexMeshOptions options;
  options.cells = cells;
  for (bool smooth : {false, true}) {
    options.smooth = smooth;
    const auto start = std::chrono::steady_clock::now();
    auto mesh = generate_hex_mesh(model.mesh, model.geometry, projector, blocks, options);
    const double t = seconds_since(start);
    if (!mesh) {
      std::fprintf(stderr, "error: %s\n", mesh.error().message.c_str());
      return 4;
    }
    std::printf("generate (cells %u, smoothing %s): %zu hexes, %zu nodes, %zu boundary quads in %.3f s = %.3g hexes/s\n", cells,
                smooth ? "on, 5 passes" : "off", mesh->hexes.size(), mesh->points.size(), mesh->boundary.size(), t,
                mesh->hexes.size() / t);
    if (!smooth) {
      const auto qstart = std::chrono::steady_clock::now();
      const HexQuality q = measure_hex_quality(*mesh, &projector);
      std::printf("quality: %.3f s, min scaled Jacobian %.6f, mean %.6f, inverted %u, max boundary distance %.3g\n",
                  seconds_since(qstart), q.min_scaled_jacobian, q.mean_scaled_jacobian, q.inverted, q.max_boundary_distance);
    }
    // Generated and exported (the figure: at most 5 s for 1M hexes).
    const auto qstart = std::chrono::steady_clock::now();
    const HexQuality q = measure_hex_quality(*mesh, nullptr);
    const double quality_s = seconds_since(qstart);
    const std::string vtu = (std::filesystem::temp_directory_path() / "dualblock_bench_hex.vtu").string();
    const auto wstart = std::chrono::steady_clock::now();
    HexMeshExport data;
    data.mesh = &*mesh;
    data.scaled_jacobian = &q.scaled_jacobian;
    data.geometry = &model.geometry;
    if (auto ok = export_hex_mesh(vtu, data); !ok) {
      std::fprintf(stderr, "error: %s\n", ok.error().message.c_str());
      return 4;
    }
    const double write_s = seconds_since(wstart);
    std::printf("  + scaled Jacobians %.3f s + VTU write %.3f s (%.1f MB): generated and exported in %.3f s (goal 5 s)\n",
                quality_s, write_s, std::filesystem::file_size(vtu) / 1e6, t + quality_s + write_s);
    std::filesystem::remove(vtu);
    std::fflush(stdout);
  }
  return 0;
}
