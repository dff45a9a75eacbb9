// Sheet tracing benchmark (issue "Dual sheets"): median / min / max time per sheet over 20 picks.
// Usage: bench_sheets [MODEL] [TETS...]   (default: S7.step at 134494, 350000 and 900000 tets)
//        bench_sheets --ui [--repeat N] [TETS...]   (default 134000 350000)
// --ui: the picks of bench/ui_latency.mjs through a Session as `dualblock serve` traces them (S7, the
// same grid points, each pick's own frame axes cycled): wall and CPU time per sheet, its tets, waves,
// face traces and stops; the table is what the UI's preview waits for on the server.
// Goal: median at most 15 ms at 134k, 30 ms at 350k, 100 ms at 900k on a 2-core machine
// (the paper's S7 row: 0.57 s on average per sheet at 134k).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "dualblock/frame/frame_math.h"
#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/io/load_model.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/session/session.h"
#include "dualblock/singularity/singularity_graph.h"

using namespace dualblock;

namespace {

double quantile(std::vector<double> xs, double q) {
  std::sort(xs.begin(), xs.end());
  return xs.empty() ? 0 : xs[std::min(xs.size() - 1, static_cast<std::size_t>(q * static_cast<double>(xs.size())))];
}

// The UI's picks (bench/ui_latency.mjs): points on a low-discrepancy grid inside the box, those inside
// the part and regular kept, each traced along its own frame axis n % 3 as the preview does.
int ui_picks(const std::vector<std::size_t>& targets, int repeat) {
  const std::filesystem::path dir = std::string(DUALBLOCK_SHARED_DIR) + "/models/mambo/Simple";
  std::printf("%7s %3s %4s %9s %9s %8s %8s %6s %7s  %s\n", "tets", "#", "axis", "wall_ms", "cpu_ms", "sheet", "status",
              "waves", "traces", "stops");
  for (std::size_t target : targets) {
    Session session;
    if (auto ok = session.execute({{"cmd", "load"}, {"path", "S7.step"}, {"tets", target}}, dir); !ok) {
      std::fprintf(stderr, "error: %s\n", ok.error().message.c_str());
      return 3;
    }
    if (auto ok = session.execute({{"cmd", "frame"}}, dir); !ok) {
      std::fprintf(stderr, "error: %s\n", ok.error().message.c_str());
      return 4;
    }
    const TetMesh& mesh = session.model()->mesh;
    const FrameStage& frames = *session.frames();
    const TetLocator& locator = session.tet_locator();
    const auto b = mesh.bounding_box();
    const double golden[3] = {0.6180339887, 0.7548776662, 0.5698402910};
    std::vector<std::pair<Vec3, Vec3>> picks;  // point, direction
    for (int i = 0; picks.size() < 20 && i < 1000; ++i) {
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = b[k] + (0.1 + 0.8 * std::fmod(i * golden[k], 1.0)) * (b[k + 3] - b[k]);
      if (!locator.inside(p)) continue;
      const TetId t = locator.locate(p);
      if (frames.singularities.tet_class[t.index()] != TetSingularity::regular) continue;
      const auto v = mesh.tet_vertices(t);
      std::array<Eigen::Quaterniond, 4> q;
      for (int j = 0; j < 4; ++j) q[j] = frames.field.rotations[v[j].index()];
      const Eigen::Matrix3d m = interpolate_frames(q, interpolation_weights(mesh, t, p)).toRotationMatrix();
      const int k = static_cast<int>(picks.size() % 3);
      picks.push_back({p, Vec3{m(0, k), m(1, k), m(2, k)}});
    }
    std::vector<double> wall, cpu;
    for (std::size_t n = 0; n < picks.size(); ++n) {
      const auto& [p, dir] = picks[n];
      const nlohmann::json command = {{"cmd", "sheet"}, {"at", {p[0], p[1], p[2]}}, {"dir", {dir[0], dir[1], dir[2]}}};
      double best_wall = 1e300, best_cpu = 1e300;
      std::shared_ptr<const DualSheet> sheet;
      for (int r = 0; r < repeat; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        auto traced = session.preview_sheet(command);
        best_cpu = std::min(best_cpu, 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
        best_wall = std::min(best_wall, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        if (!traced) {
          std::fprintf(stderr, "pick %zu: %s\n", n, traced.error().message.c_str());
          break;
        }
        sheet = *traced;
      }
      if (!sheet) continue;
      wall.push_back(best_wall), cpu.push_back(best_cpu);
      // A fingerprint of the sheet (pieces, cuts, surface), to compare builds: equal sheets, equal hashes.
      std::uint64_t hash = 1469598103934665603ull;
      auto mix = [&](const void* data, std::size_t bytes) {
        for (std::size_t b = 0; b < bytes; ++b) hash = (hash ^ static_cast<const unsigned char*>(data)[b]) * 1099511628211ull;
      };
      for (const SheetTetPiece& piece : sheet->pieces) mix(&piece.tet, 4), mix(&piece.normal, 24), mix(&piece.cuts, 16);
      for (const EdgeCut& c : sheet->cuts) mix(&c.edge, 4), mix(&c.t, 8), mix(&c.normal, 24);
      for (const Vec3& p : sheet->surface_points) mix(&p, 24);
      std::string stops = fmt::format("{:016x} ", hash);
      for (const SheetStop& s : sheet->stops) stops += std::string(to_string(s.reason)) + "x" + std::to_string(s.tets) + " ";
      std::printf("%7zu %3zu %4zu %9.2f %9.2f %8zu %8s %6zu %7zu  %s\n", mesh.num_tets(), n, n % 3, best_wall, best_cpu,
                  sheet->tets().size(), sheet->status == SheetStatus::closed ? "closed" : "stopped", sheet->waves,
                  sheet->face_traces, stops.c_str());
      std::fflush(stdout);
    }
    std::printf("%7zu tets: wall median %.1f p90 %.1f max %.1f ms; cpu median %.1f p90 %.1f max %.1f ms (best of %d)\n",
                mesh.num_tets(), quantile(wall, 0.5), quantile(wall, 0.9), quantile(wall, 1.0), quantile(cpu, 0.5),
                quantile(cpu, 0.9), quantile(cpu, 1.0), repeat);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--ui") == 0) {
    int repeat = 1;
    std::vector<std::size_t> targets;
    for (int i = 2; i < argc; ++i) {
      if (std::strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
      else targets.push_back(std::stoul(argv[i]));
    }
    if (targets.empty()) targets = {134000, 350000};
    return ui_picks(targets, repeat);
  }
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
