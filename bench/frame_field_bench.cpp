// Frame field generation benchmark (issue "Frame fields"): time, peak memory, energy and
// singular counts, with gmsh's meshing time of the same mesh beside it.
// Usage: bench_frame [MODEL] [TETS...]   (default: S7.step at 134494, 350000 and 900000 tets)
// Goal: at most 3 s, 10 s, 30 s on a 2-core machine, under 1.5 GB at 900k tets.
// Each size runs in its own process so the peak memory is that size's own.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/io/load_model.h"
#include "dualblock/singularity/singularity_graph.h"

using namespace dualblock;

namespace {

double peak_memory_mb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

int run_one(const std::string& model_path, std::size_t target) {
  LoadOptions options;
  options.target_tets = target;
  auto model = load_model(model_path, options);
  if (!model) {
    std::fprintf(stderr, "error: %s\n", model.error().message.c_str());
    return 3;
  }
  const auto start = std::chrono::steady_clock::now();
  auto field = generate_frame_field(model->mesh, model->geometry);
  const double frame_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!field) {
    std::fprintf(stderr, "error: %s\n", field.error().message.c_str());
    return 4;
  }
  const auto sing_start = std::chrono::steady_clock::now();
  const SingularityGraph graph = detect_singularities(model->mesh, field->field);
  const double sing_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - sing_start).count();
  std::printf("%9zu %9zu %8.2f %8.2f %8.3f %6d %11.4e %8.3f %7zu %5zu %5zu %5zu %8.0f\n", target, model->mesh.num_tets(),
              model->info.mesh_seconds, frame_s, sing_s, field->metrics.iterations, field->metrics.energy_per_edge,
              field->metrics.alignment_deg_max, graph.singular_tets(), graph.lines.size(), graph.interior_points(),
              graph.boundary_points(), peak_memory_mb());
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string model = std::string(DUALBLOCK_SHARED_DIR) + "/models/mambo/Simple/S7.step";
  std::vector<std::size_t> targets = {134494, 350000, 900000};
  if (argc > 1) model = argv[1];
  if (argc > 2) {
    targets.clear();
    for (int i = 2; i < argc; ++i) targets.push_back(std::stoul(argv[i]));
  }
  std::printf("model: %s\n", model.c_str());
  std::printf("%9s %9s %8s %8s %8s %6s %11s %8s %7s %5s %5s %5s %8s\n", "target", "tets", "gmsh_s", "frame_s", "sing_s",
              "iters", "E/edge", "align", "singT", "lines", "ptsI", "ptsB", "peak_MB");
  std::fflush(stdout);
  for (std::size_t target : targets) {
    const pid_t pid = ::fork();
    if (pid == 0) ::_exit(run_one(model, target));
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return 4;
  }
  std::printf("goal: frame_s <= 3 / 10 / 30 s at 134k / 350k / 900k tets; peak < 1536 MB at 900k\n");
  return 0;
}
