// Validity check and block extraction on MAMBO S7 with its blocking journal (tests/e2e/mambo/S7.jsonl,
// 15 sheets) at the paper's 134k tets and at about 350k, next to the goals at 134k (check 20 ms,
// blocks 100 ms). Usage: bench_blocks [REPETITIONS] (default 10).
// The journal runs through a Session up to its sheets; then `build_dual_structure` + `check_validity`
// ("check") and `extract_blocks` ("blocks") are called directly REPETITIONS times each, and the median,
// min and max are printed. Figures only: nothing here asserts a time.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dualblock/blocks/block_structure.h"
#include "dualblock/dual/validity.h"
#include "dualblock/session/session.h"

using namespace dualblock;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Stats {
  double median, min, max;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front(), v.back()};
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void run(const fs::path& journal, std::size_t tets, int reps, double goal_check, double goal_blocks) {
  Session session;
  std::ifstream in(journal);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    json cmd = json::parse(line);
    const std::string name = cmd.at("cmd");
    if (name == "check" || name == "blocks" || name == "hex" || name == "export") continue;
    if (name == "load") cmd["tets"] = tets;
    const Status s = session.execute(cmd, journal.parent_path());
    if (!s.ok()) {
      std::printf("  %s failed: %s\n", cmd.dump().c_str(), s.error().message.c_str());
      return;
    }
  }
  const SessionState& st = session.state();
  const TetMesh& mesh = st.model->mesh;
  const GeometryModel& geometry = st.model->geometry;
  const SingularityGraph& singularities = st.frames->singularities;
  std::vector<SheetRef> refs;
  std::size_t closed = 0;
  for (const SessionSheet& s : st.sheets) {
    refs.push_back({s.id, s.sheet.get()});
    closed += s.sheet->stops.empty();
  }
  const BoundaryProjector projector(mesh, geometry);

  std::vector<double> t_check, t_blocks;
  DualStructure dual;
  ValidityReport validity;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    dual = build_dual_structure(mesh, geometry, singularities, refs);
    validity = check_validity(mesh, geometry, singularities, refs, dual);
    t_check.push_back(seconds_since(t0));
  }
  std::string outcome;
  std::size_t n_blocks = 0;
  bool conforming = false;
  for (int i = 0; i < reps && validity.valid; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto blocks = extract_blocks(mesh, geometry, projector, refs, dual);
    t_blocks.push_back(seconds_since(t0));
    if (!blocks) {
      outcome = blocks.error().message;
      break;
    }
    n_blocks = blocks->blocks.size();
    conforming = blocks->conforming;
  }
  std::printf("S7 at %zu tets (asked %zu): %zu sheets (%zu closed), %zu zones, %zu dual nodes, %s\n", mesh.num_tets(),
              tets, refs.size(), closed, dual.zones.size(), dual.nodes.size(), validity.valid ? "valid" : "INVALID");
  const Stats c = stats(t_check);
  std::printf("  check  (build_dual_structure + check_validity) x%d: median %.4f s, min %.4f, max %.4f", reps, c.median,
              c.min, c.max);
  if (goal_check > 0) std::printf("   goal %.3f s: %s", goal_check, c.median <= goal_check ? "met" : "not met");
  std::printf("\n");
  if (t_blocks.empty()) {
    std::printf("  blocks: not run (the structure is invalid)\n");
    return;
  }
  const Stats b = stats(t_blocks);
  std::printf("  blocks (extract_blocks) x%zu: median %.4f s, min %.4f, max %.4f", t_blocks.size(), b.median, b.min, b.max);
  if (goal_blocks > 0) std::printf("   goal %.3f s: %s", goal_blocks, b.median <= goal_blocks ? "met" : "not met");
  std::printf("\n");
  if (!outcome.empty())
    std::printf("  blocks failed: %s\n", outcome.c_str());
  else
    std::printf("  %zu blocks, %s\n", n_blocks, conforming ? "conforming" : "NOT conforming");
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  const fs::path journal = fs::path(DUALBLOCK_SOURCE_DIR) / "tests" / "e2e" / "mambo" / "S7.jsonl";
  if (!fs::exists(fs::path(DUALBLOCK_SOURCE_DIR) / ".." / "shared" / "models" / "mambo" / "Simple" / "S7.step")) {
    std::printf("no S7.step under ../shared/models/mambo/Simple: nothing to run\n");
    return 0;
  }
  run(journal, 134494, reps, 0.020, 0.100);
  run(journal, 350000, reps, 0, 0);
  return 0;
}
