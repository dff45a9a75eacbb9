// Loading + meshing benchmark: time to the first possible pick (CAD import, tet mesh, frame field
// and singularities), per gmsh 3D algorithm and thread count, and whether gmsh's mesh is the same
// when run again (determinism).
// Usage: bench_load [MODEL] [TETS...]   (default: S7.step at 134494 and 350000 tets)
// Goals (issue 19): S7 at 134k tets to the first pick in <= 3 s, 350k in <= 8 s on 2 cores.
// Also printed: our overhead (load - read - mesh) beside gmsh's meshing time (goal <= 20%).
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/io/load_model.h"
#include "dualblock/singularity/singularity_graph.h"

using namespace dualblock;

namespace {

// FNV-1a over the points and tets: equal meshes, equal hashes.
std::uint64_t mesh_hash(const TetMesh& mesh) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  for (const Vec3& p : mesh.points()) mix(&p, sizeof p);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    const auto v = mesh.tet_vertices(TetId(static_cast<std::uint32_t>(t)));
    mix(v.data(), sizeof v);
  }
  return h;
}

struct Config {
  const char* name;
  int algorithm3d;
  int threads;
  bool in_child = true;  // gmsh meshes in a child process (progress, cancel) or in this one
};

}  // namespace

int main(int argc, char** argv) {
  std::string model = std::string(DUALBLOCK_SHARED_DIR) + "/models/mambo/Simple/S7.step";
  std::vector<std::size_t> targets = {134494, 350000};
  if (argc > 1) model = argv[1];
  if (argc > 2) {
    targets.clear();
    for (int i = 2; i < argc; ++i) targets.push_back(std::stoul(argv[i]));
  }
  const std::vector<Config> configs = {{"delaunay", 1, 1}, {"del-here", 1, 1, false}, {"hxt", 10, 1}, {"hxt", 10, 2}};
  std::printf("model: %s\n", model.c_str());
  std::printf("%8s %-9s %3s %8s %7s %7s %7s %7s %8s %6s %s\n", "target", "algo", "thr", "tets", "read_s", "gmsh_s", "ours_s",
              "frame_s", "pick_s", "ovh", "mesh hash, same when run again");
  for (std::size_t target : targets)
    for (const Config& config : configs) {
      LoadOptions options;
      options.target_tets = target;
      options.algorithm3d = config.algorithm3d;
      options.threads = config.threads;
      options.mesh_in_child = config.in_child;
      auto loaded = load_model(model, options);
      if (!loaded) {
        std::fprintf(stderr, "error: %s\n", loaded.error().message.c_str());
        return 3;
      }
      const auto frame_start = std::chrono::steady_clock::now();
      auto field = generate_frame_field(loaded->mesh, loaded->geometry);
      if (!field) {
        std::fprintf(stderr, "error: %s\n", field.error().message.c_str());
        return 3;
      }
      const auto singularities = detect_singularities(loaded->mesh, field->field);
      (void)singularities;
      const double frame_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - frame_start).count();
      auto again = load_model(model, options);
      const bool same = again && mesh_hash(again->mesh) == mesh_hash(loaded->mesh);
      const LoadInfo& info = loaded->info;
      const double ours = info.load_seconds - info.read_seconds - info.mesh_seconds;
      std::printf("%8zu %-9s %3d %8zu %7.3f %7.3f %7.3f %7.3f %8.3f %5.1f%% %016llx %s\n", target, config.name, config.threads,
                  loaded->mesh.num_tets(), info.read_seconds, info.mesh_seconds, ours, frame_s, info.load_seconds + frame_s,
                  100 * ours / info.mesh_seconds, static_cast<unsigned long long>(mesh_hash(loaded->mesh)), same ? "yes" : "NO");
      std::fflush(stdout);
    }
  std::printf("goals: first pick (pick_s) <= 3 s at 134k tets, <= 8 s at 350k (2 cores); overhead <= 20%% of gmsh_s\n");
  return 0;
}
