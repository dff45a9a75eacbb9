// Loading + meshing benchmark: how much time dualblock adds beyond gmsh's own work.
// Usage: bench_load [MODEL] [TETS...]   (default: S7.step at 134494 and 900000 tets)
// Target (issue "Foundation"): our overhead (load - read - mesh) at most 20% of gmsh's meshing time.
#include <cstdio>
#include <string>
#include <vector>

#include "dualblock/io/load_model.h"

using namespace dualblock;

int main(int argc, char** argv) {
  std::string model = std::string(DUALBLOCK_SHARED_DIR) + "/models/mambo/Simple/S7.step";
  std::vector<std::size_t> targets = {134494, 900000};
  if (argc > 1) model = argv[1];
  if (argc > 2) {
    targets.clear();
    for (int i = 2; i < argc; ++i) targets.push_back(std::stoul(argv[i]));
  }
  std::printf("model: %s\n", model.c_str());
  std::printf("%10s %10s %10s %10s %10s %10s %10s %9s\n", "target", "tets", "vertices", "read_s", "gmsh_s", "ours_s",
              "total_s", "overhead");
  int failures = 0;
  for (std::size_t target : targets) {
    LoadOptions options;
    options.target_tets = target;
    auto loaded = load_model(model, options);
    if (!loaded) {
      std::fprintf(stderr, "error: %s\n", loaded.error().message.c_str());
      return 3;
    }
    const LoadInfo& info = loaded->info;
    const double ours = info.load_seconds - info.read_seconds - info.mesh_seconds;
    const double overhead = ours / info.mesh_seconds;
    std::printf("%10zu %10zu %10zu %10.3f %10.3f %10.3f %10.3f %8.1f%%\n", target, loaded->mesh.num_tets(),
                loaded->mesh.num_vertices(), info.read_seconds, info.mesh_seconds, ours, info.load_seconds, 100 * overhead);
    if (overhead > 0.20) ++failures;
  }
  std::printf("target: overhead <= 20%% of gmsh's meshing time: %s\n", failures ? "MISSED" : "met");
  return 0;
}
