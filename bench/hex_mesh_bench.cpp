// Hex meshing benchmark (issues 6 and 15): generation and optimisation time, and the quality before
// and after the optimisation, as a table.
// Usage: bench_hex [--hexes N] [--cells N] [--size S] [JOURNAL...]
// Default: the 8-block cube (tests/e2e/cube_6_sheets.jsonl), MAMBO S7 and S40 (tests/e2e/mambo) at
// about N = 1,000,000 hexes: the same count on every block edge, round(cbrt(N / blocks)), or --cells,
// or the `hex` command's cell size --size (S7 at 1.5: 130,302 hexes). A journal whose blocks `hex`
// refuses (S40 today) prints the reason and the others go on.
// Columns: optimise in wall seconds and, in brackets, processor seconds of all threads (on a shared
// machine wall time counts the others' load); the per-stage times go to stderr.
// Each journal runs once through a Session (CAD projection as the CLI uses it; its time is not
// counted). "generate" is generate_hex_mesh without optimisation or smoothing; "optimise" is
// optimise_hex_mesh on that mesh; "smooth" the guarded smoothing after it (the `hex` command's
// default does all three); then the VTU write of the result.
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "dualblock/hex/generate_hex_mesh.h"
#include "dualblock/hex/hex_quality.h"
#include "dualblock/hex/optimise_hex_mesh.h"
#include "dualblock/hex/smooth_hex_mesh.h"
#include "dualblock/io/export_hex_mesh.h"
#include "dualblock/session/session.h"

using namespace dualblock;

namespace {
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int bench_one(const std::string& journal, double target_hexes, std::uint32_t fixed_cells, double size) {
  Session session;
  const JournalRunResult run = run_journal(session, journal);
  if (!run.status.ok() || session.blocks() == nullptr) {
    std::fprintf(stderr, "error: %s: %s\n", journal.c_str(),
                 run.status.ok() ? "the journal made no blocks" : run.status.error().message.c_str());
    return 3;
  }
  const Model& model = *session.model();
  const BlockStructure& blocks = session.blocks()->blocks;
  const BoundaryProjector projector(model.mesh, model.geometry);
  HexMeshOptions options;
  if (size > 0)
    options.size = size;
  else
    options.cells = fixed_cells ? fixed_cells
                                : static_cast<std::uint32_t>(std::max(1.0, std::round(std::cbrt(target_hexes / blocks.blocks.size()))));
  options.optimise = false;
  options.smooth = false;
  auto start = std::chrono::steady_clock::now();
  HexMeshPasses passes;
  auto mesh = generate_hex_mesh(model.mesh, model.geometry, projector, blocks, options, {}, &passes);
  const double generate_s = seconds_since(start);
  if (!mesh) {
    std::fprintf(stderr, "error: %s\n", mesh.error().message.c_str());
    return 4;
  }
  start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  auto report = optimise_hex_mesh(*mesh, projector);
  const double optimise_s = seconds_since(start);
  // Processor time of all threads: on a shared machine, wall time over-counts (others' load).
  const double optimise_cpu_s = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  if (!report) {
    std::fprintf(stderr, "error: %s\n", report.error().message.c_str());
    return 4;
  }
  start = std::chrono::steady_clock::now();
  auto smoothed = smooth_hex_mesh(*mesh, projector);
  const double smooth_s = seconds_since(start);
  if (!smoothed) {
    std::fprintf(stderr, "error: %s\n", smoothed.error().message.c_str());
    return 4;
  }
  const HexQuality q = measure_hex_quality(*mesh, &projector);
  start = std::chrono::steady_clock::now();
  const std::string vtu = (std::filesystem::temp_directory_path() / "dualblock_bench_hex.vtu").string();
  HexMeshExport data;
  data.mesh = &*mesh;
  data.scaled_jacobian = &q.scaled_jacobian;
  data.geometry = &model.geometry;
  if (auto ok = export_hex_mesh(vtu, data); !ok) {
    std::fprintf(stderr, "error: %s\n", ok.error().message.c_str());
    return 4;
  }
  const double write_s = seconds_since(start);
  std::filesystem::remove(vtu);
  std::fprintf(stderr,
               "%s: region %zu nodes, %d restarts, %d untangling iterations (%.2f s), %d quality sweeps (%.2f s), lift %.2f s, %zu moves\n",
               journal.c_str(), report->region_nodes, report->restarts, report->untangle_iterations, report->untangle_seconds,
               report->quality_sweeps, report->quality_seconds, report->lift_seconds, report->moves);
  const std::string name = std::filesystem::path(journal).stem().string();
  const std::string resolution = options.cells ? "cells " + std::to_string(*options.cells) : fmt::format("size {}", *options.size);
  std::printf("| %s | %zu | %s | %zu | %.2f | %.2f (%.2f) | %.2f | %.2f | %u -> %u | %.3f -> %.3f | %.3f -> %.3f | %zu | %.2g |\n",
              name.c_str(), blocks.blocks.size(), resolution.c_str(), mesh->hexes.size(), generate_s, optimise_s, optimise_cpu_s, smooth_s, write_s,
              report->inverted_before, q.inverted, report->min_scaled_jacobian_before, q.min_scaled_jacobian,
              report->mean_scaled_jacobian_before, q.mean_scaled_jacobian, passes.block_angle_problems.size(),
              q.max_boundary_distance);
  std::fflush(stdout);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  double hexes = 1e6;
  std::uint32_t cells = 0;
  double size = 0;
  std::vector<std::string> journals;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--hexes" && i + 1 < argc) {
      hexes = std::stod(argv[++i]);
    } else if (a == "--size" && i + 1 < argc) {
      size = std::stod(argv[++i]);
    } else if (a == "--cells" && i + 1 < argc) {
      cells = static_cast<std::uint32_t>(std::stoul(argv[++i]));
    } else {
      journals.push_back(a);
    }
  }
  if (journals.empty()) {
    const std::string dir = std::string(DUALBLOCK_SOURCE_DIR) + "/tests/e2e/";
    journals = {dir + "cube_6_sheets.jsonl", dir + "mambo/S7.jsonl", dir + "mambo/S40.jsonl"};
  }
  std::printf("| journal | blocks | cells | hexes | generate s | optimise s (CPU s) | smooth s | VTU s | inverted before -> after | "
              "min SJ before -> after | mean SJ before -> after | flat block angles | max boundary distance |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  int status = 0;
  for (const auto& j : journals) status = std::max(status, bench_one(j, hexes, cells, size));
  return status;
}
