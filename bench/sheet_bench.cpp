// Sheet tracing benchmark (issue "Dual sheets"): median / min / max time per sheet over 20 picks.
// Usage: bench_sheets [MODEL] [TETS...]   (default: S7.step at 134494, 350000 and 900000 tets)
// Goal: median at most 15 ms at 134k, 30 ms at 350k, 100 ms at 900k on a 2-core machine
// (the paper's S7 row: 0.57 s on average per sheet at 134k).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/io/load_model.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/singularity/singularity_graph.h"

using namespace dualblock;

int main(int argc, char** argv) {
  std::string model_path = std::string(DUALBLOCK_SHARED_DIR) + "/models/mambo/Simple/S7.step";
  std::vector<std::size_t> targets = {134494, 350000, 900000};
  if (argc > 1) model_path = argv[1];
  if (argc > 2) {
    targets.clear();
    for (int i = 2; i < argc; ++i) targets.push_back(std::stoul(argv[i]));
  }
  std::printf("model: %s\n", model_path.c_str());
  std::printf("%9s %9s %6s %9s %9s %9s %9s %7s %7s\n", "target", "tets", "picks", "median_ms", "min_ms", "max_ms",
              "mean_tets", "closed", "stopped");
  for (std::size_t target : targets) {
    LoadOptions options;
    options.target_tets = target;
    auto model = load_model(model_path, options);
    if (!model) {
      std::fprintf(stderr, "error: %s\n", model.error().message.c_str());
      return 3;
    }
    auto field = generate_frame_field(model->mesh, model->geometry);
    if (!field) {
      std::fprintf(stderr, "error: %s\n", field.error().message.c_str());
      return 4;
    }
    const SingularityGraph graph = detect_singularities(model->mesh, field->field);
    // 20 picks: regular tets drawn with a fixed seed, each with one of the three world axes.
    std::mt19937 rng(12345);
    std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(model->mesh.num_tets() - 1));
    std::vector<double> ms;
    std::size_t tets = 0, closed = 0, stopped = 0;
    for (int i = 0; ms.size() < 20 && i < 1000; ++i) {
      const TetId t(pick(rng));
      if (graph.tet_class[t.index()] != TetSingularity::regular) continue;
      const Vec3 dir = i % 3 == 0 ? Vec3{1, 0, 0} : i % 3 == 1 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
      const auto start = std::chrono::steady_clock::now();
      auto sheet = trace_sheet(model->mesh, field->field, graph, t, dir);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      if (!sheet) continue;
      tets += sheet->tets().size();
      (sheet->status == SheetStatus::closed ? closed : stopped)++;
    }
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    std::printf("%9zu %9zu %6zu %9.2f %9.2f %9.2f %9zu %7zu %7zu\n", target, model->mesh.num_tets(), ms.size(),
                sorted[sorted.size() / 2], sorted.front(), sorted.back(), tets / std::max<std::size_t>(ms.size(), 1), closed,
                stopped);
    std::fflush(stdout);
  }
  std::printf("goal: median <= 15 / 30 / 100 ms at 134k / 350k / 900k tets\n");
  return 0;
}
