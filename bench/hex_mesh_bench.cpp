// Hex meshing benchmark (issues 6 and 15): generation and optimisation time, and the quality before
// and after the optimisation, as a table.
// Usage: bench_hex [--hexes N] [--cells N] [--size S] [--coarse N] [--coarse-target Q] [--smooth]
//                  [--rings N] [--target Q]
//                  [--baseline] [JOURNAL...]
// Default: the 8-block cube (tests/e2e/cube_6_sheets.jsonl), MAMBO S7 and S40 (tests/e2e/mambo) at
// about N = 1,000,000 hexes: the same count on every block edge, round(cbrt(N / blocks)), or --cells,
// or the `hex` command's cell size --size (S7 at 1.5: 130,302 hexes). A journal whose blocks `hex`
// refuses (S40 today) prints the reason and the others go on.
// Rows: "multilevel" is the `hex` command's path (HexMeshOptions::coarse_cells, --coarse: the coarse
// level's cells, 0 none; --coarse-target its optimisation target; --rings and --target the
// optimisation's HexOptimiseOptions::rings and target_quality; --smooth Catmull-Rom
// refinement instead of trilinear);
// --baseline adds the single-level path first ("TFI": the TFI mesh, then optimise_hex_mesh). The
// `hex` path reads "TFI start kept" when of its starts (generate_hex_mesh.h) the TFI's won.
// Columns: "generate" is generate_hex_mesh without optimisation or smoothing (the TFI mesh, whose
// quality is the "TFI" figure); "generate+optimise" the whole path in wall seconds and, in brackets,
// processor seconds of all threads (on a shared machine wall time counts the others' load), split
// into the coarse level (meshed and optimised), the interpolation from it, and the target's
// optimisation; "smooth" the guarded smoothing after it (the `hex` command's default does it too);
// then the VTU write of the result. Per-stage figures go to stderr.
// Each journal runs once through a Session (CAD projection as the CLI uses it; its time is not counted).
#include <algorithm>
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

struct BenchOptions {
  double target_hexes = 1e6;
  std::uint32_t cells = 0;
  double size = 0;
  std::uint32_t coarse_cells = HexMeshOptions{}.coarse_cells;
  double coarse_target = HexMeshOptions{}.coarse_target_quality;
  bool smooth = HexMeshOptions{}.refine.smooth;    // Catmull-Rom refinement instead of trilinear
  int rings = HexOptimiseOptions{}.rings;
  double target = HexOptimiseOptions{}.target_quality;
  bool baseline = false;  // also the single-level path: TFI, then optimise_hex_mesh
};

struct Row {
  std::size_t hexes = 0;
  double total_s = 0, cpu_s = 0, coarse_s = 0, refine_s = 0, optimise_s = 0, smooth_s = 0, write_s = 0;
  std::uint64_t coarse_hexes = 0;
  HexOptimiseReport report;
  HexQuality quality;
};

double cpu_seconds_since(std::clock_t start) { return double(std::clock() - start) / CLOCKS_PER_SEC; }

// Smoothing, quality and the VTU write of an optimised mesh.
bool finish(HexMesh& mesh, const Model& model, const BoundaryProjector& projector, Row& row) {
  auto start = std::chrono::steady_clock::now();
  auto smoothed = smooth_hex_mesh(mesh, projector);
  row.smooth_s = seconds_since(start);
  if (!smoothed) return std::fprintf(stderr, "error: %s\n", smoothed.error().message.c_str()), false;
  row.quality = measure_hex_quality(mesh, &projector);
  start = std::chrono::steady_clock::now();
  const std::string vtu = (std::filesystem::temp_directory_path() / "dualblock_bench_hex.vtu").string();
  HexMeshExport data;
  data.mesh = &mesh;
  data.scaled_jacobian = &row.quality.scaled_jacobian;
  data.geometry = &model.geometry;
  if (auto ok = export_hex_mesh(vtu, data); !ok) return std::fprintf(stderr, "error: %s\n", ok.error().message.c_str()), false;
  row.write_s = seconds_since(start);
  std::filesystem::remove(vtu);
  row.hexes = mesh.hexes.size();
  // The three blocks with the lowest minimum.
  std::vector<std::pair<double, std::uint32_t>> worst(mesh.blocks.size(), {2.0, 0});
  for (std::uint32_t b = 0; b < worst.size(); ++b) worst[b].second = b;
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h)
    worst[mesh.hex_block[h]].first = std::min(worst[mesh.hex_block[h]].first, row.quality.scaled_jacobian[h]);
  std::sort(worst.begin(), worst.end());
  std::fprintf(stderr, "  worst blocks:");
  for (std::size_t i = 0; i < worst.size() && i < 4; ++i) std::fprintf(stderr, " %u (%.3f)", worst[i].second, worst[i].first);
  std::fprintf(stderr, "\n");
  return true;
}

void print_row(const std::string& name, std::size_t blocks, const std::string& resolution, const char* path, double generate_s,
               const Row& r, std::size_t flat, const HexQuality& tfi) {
  std::printf("| %s | %zu | %s | %zu | %s | %.2f | %.2f (%.2f) | %.2f / %.2f / %.2f | %.2f | %.2f | %u -> %u -> %u | %.3f -> %.3f | %.3f -> %.3f | %zu | %.2g |\n",
              name.c_str(), blocks, resolution.c_str(), r.hexes, path, generate_s, r.total_s, r.cpu_s, r.coarse_s, r.refine_s,
              r.optimise_s, r.smooth_s, r.write_s, tfi.inverted, r.report.inverted_after, r.quality.inverted,
              tfi.min_scaled_jacobian, r.quality.min_scaled_jacobian, tfi.mean_scaled_jacobian, r.quality.mean_scaled_jacobian,
              flat, r.quality.max_boundary_distance);
  std::fflush(stdout);
}

int bench_one(const std::string& journal, const BenchOptions& bo) {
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
  if (bo.size > 0)
    options.size = bo.size;
  else
    options.cells = bo.cells ? bo.cells
                             : static_cast<std::uint32_t>(std::max(1.0, std::round(std::cbrt(bo.target_hexes / blocks.blocks.size()))));
  options.optimise = false;
  options.smooth = false;
  options.coarse_cells = bo.coarse_cells;
  options.coarse_target_quality = bo.coarse_target;
  options.refine.smooth = bo.smooth;
  options.optimisation.rings = bo.rings;
  options.optimisation.target_quality = bo.target;
  // The TFI mesh: "generate" and the "before" figures.
  auto start = std::chrono::steady_clock::now();
  HexMeshPasses passes;
  auto mesh = generate_hex_mesh(model.mesh, model.geometry, projector, blocks, options, {}, &passes);
  const double generate_s = seconds_since(start);
  if (!mesh) return std::fprintf(stderr, "error: %s\n", mesh.error().message.c_str()), 4;
  const HexQuality tfi = measure_hex_quality(*mesh, nullptr);
  const std::string name = std::filesystem::path(journal).stem().string();
  const std::string resolution = options.cells ? "cells " + std::to_string(*options.cells) : fmt::format("size {}", *options.size);
  const std::size_t flat = passes.block_angle_problems.size();
  if (bo.baseline) {
    // Single level: optimise_hex_mesh on the TFI mesh (total: generate + optimise).
    Row row;
    start = std::chrono::steady_clock::now();
    const std::clock_t cpu = std::clock();
    auto report = optimise_hex_mesh(*mesh, projector, options.optimisation);
    row.optimise_s = seconds_since(start);
    row.cpu_s = cpu_seconds_since(cpu);
    if (!report) return std::fprintf(stderr, "error: %s\n", report.error().message.c_str()), 4;
    row.total_s = generate_s + row.optimise_s;
    row.report = *report;
    if (!finish(*mesh, model, projector, row)) return 4;
    print_row(name, blocks.blocks.size(), resolution, "TFI", generate_s, row, flat, tfi);
  }
  // Multilevel (the `hex` command's default): generate with optimisation, smoothing apart.
  options.optimise = true;
  Row row;
  passes = {};
  start = std::chrono::steady_clock::now();
  const std::clock_t cpu = std::clock();
  mesh = generate_hex_mesh(model.mesh, model.geometry, projector, blocks, options, {}, &passes);
  row.total_s = seconds_since(start);
  row.cpu_s = cpu_seconds_since(cpu);
  if (!mesh) return std::fprintf(stderr, "error: %s\n", mesh.error().message.c_str()), 4;
  row.coarse_s = passes.coarse_seconds, row.refine_s = passes.refine_seconds, row.optimise_s = passes.optimise_seconds;
  row.report = passes.optimisation;
  const HexOptimiseReport& r = row.report;
  std::string ran;
  for (const auto& p : r.passes) ran += (ran.empty() ? "" : ",") + p;
  std::fprintf(stderr, "%s %s: passes %s, coarse %llu hexes, region %zu nodes, %d restarts, %d untangling iterations (%.2f s), "
               "%d quality sweeps (%.2f s), lift %.2f s, %zu moves\n",
               name.c_str(), resolution.c_str(), ran.c_str(), static_cast<unsigned long long>(passes.coarse_hexes), r.region_nodes,
               r.restarts, r.untangle_iterations, r.untangle_seconds, r.quality_sweeps, r.quality_seconds, r.lift_seconds, r.moves);
  const HexOptimiseReport& c = passes.coarse_optimisation;
  std::fprintf(stderr, "%s %s: coarse level: inverted %u -> %u, min SJ %.3f -> %.3f, mean %.3f -> %.3f; interpolated: %u inverted, min %.3f, mean %.3f\n",
               name.c_str(), resolution.c_str(), c.inverted_before, c.inverted_after, c.min_scaled_jacobian_before,
               c.min_scaled_jacobian_after, c.mean_scaled_jacobian_before, c.mean_scaled_jacobian_after, passes.refined_inverted,
               passes.refined_min_scaled_jacobian, passes.refined_mean_scaled_jacobian);
  if (!finish(*mesh, model, projector, row)) return 4;
  print_row(name, blocks.blocks.size(), resolution, passes.coarse_hexes ? "multilevel" : "TFI start kept", generate_s, row,
            flat, tfi);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  BenchOptions bo;
  std::vector<std::string> journals;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--hexes" && i + 1 < argc) {
      bo.target_hexes = std::stod(argv[++i]);
    } else if (a == "--size" && i + 1 < argc) {
      bo.size = std::stod(argv[++i]);
    } else if (a == "--cells" && i + 1 < argc) {
      bo.cells = static_cast<std::uint32_t>(std::stoul(argv[++i]));
    } else if (a == "--coarse" && i + 1 < argc) {
      bo.coarse_cells = static_cast<std::uint32_t>(std::stoul(argv[++i]));
    } else if (a == "--coarse-target" && i + 1 < argc) {
      bo.coarse_target = std::stod(argv[++i]);
    } else if (a == "--rings" && i + 1 < argc) {
      bo.rings = std::stoi(argv[++i]);
    } else if (a == "--target" && i + 1 < argc) {
      bo.target = std::stod(argv[++i]);
    } else if (a == "--smooth") {
      bo.smooth = true;
    } else if (a == "--baseline") {
      bo.baseline = true;
    } else {
      journals.push_back(a);
    }
  }
  if (journals.empty()) {
    const std::string dir = std::string(DUALBLOCK_SOURCE_DIR) + "/tests/e2e/";
    journals = {dir + "cube_6_sheets.jsonl", dir + "mambo/S7.jsonl", dir + "mambo/S40.jsonl"};
  }
  std::printf("| journal | blocks | cells | hexes | path | generate s | generate+optimise s (CPU s) | coarse / refine / optimise s | "
              "smooth s | VTU s | inverted TFI -> optimised -> smoothed | min SJ TFI -> final | mean SJ TFI -> final | "
              "flat block angles | max boundary distance |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  int status = 0;
  for (const auto& j : journals) status = std::max(status, bench_one(j, bo));
  return status;
}
