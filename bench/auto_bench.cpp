// `auto` over every shared model: blocked or not, sheets, blocks, the hex mesh's min scaled Jacobian and
// seconds per part, and the count blocked beside AlgoHex's 19 of 189 HexMe meshes (the reference for an
// automatic frame-field hex mesher). Figures only: nothing here asserts.
// Usage: bench_auto [--tets N (30000)] [--time-limit S (120)] [--tau T] [--only SUBSTRING]
// Each part: load (CAD at N tets; the GMDS mesh as it is, with its own frames), frame, auto.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <algorithm>

#include <fmt/format.h>

#include "dualblock/session/session.h"

using namespace dualblock;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Part {
  fs::path path;
  bool own_frames = false;  // a GMDS .vtk with FF_* vectors
};

std::vector<Part> shared_parts() {
  std::vector<Part> parts = {{fs::path(DUALBLOCK_SOURCE_DIR) / "tests/data/models/cube.geo"}};
  const fs::path shared = DUALBLOCK_SHARED_DIR "/models";
  std::vector<fs::path> hexme;
  for (const auto& e : fs::directory_iterator(shared / "hexme")) {
    const std::string ext = e.path().extension().string();
    if (ext == ".geo" || ext == ".stp" || ext == ".step") hexme.push_back(e.path());
  }
  std::sort(hexme.begin(), hexme.end());
  for (const auto& p : hexme) parts.push_back({p});
  for (const char* s : {"S7", "S34", "S40"}) parts.push_back({shared / "mambo/Simple" / (std::string(s) + ".step")});
  parts.push_back({shared / "gmds/simpleCubeV2_FF.vtk", true});
  return parts;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t tets = 30000;
  double time_limit = 120;
  std::optional<double> tau;
  std::string only;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--tets")) tets = std::strtoul(argv[i + 1], nullptr, 10);
    else if (!std::strcmp(argv[i], "--time-limit")) time_limit = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--tau")) tau = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--only")) only = argv[i + 1];
  }
  std::printf("bench_auto: %zu tets, time limit %.0f s%s\n", tets, time_limit, tau ? (" , tau " + std::to_string(*tau)).c_str() : "");
  std::printf("%-28s %-8s %7s %6s %7s %7s %7s %8s\n", "part", "auto", "sheets", "blocks", "min SJ", "tried", "load+fr", "auto s");
  int parts = 0, blocked = 0;
  for (const Part& part : shared_parts()) {
    if (!only.empty() && part.path.string().find(only) == std::string::npos) continue;
    ++parts;
    Session session;
    json load = {{"cmd", "load"}, {"path", part.path.string()}};
    if (!part.own_frames) load["tets"] = tets;
    json frame = {{"cmd", "frame"}};
    if (part.own_frames) frame["source"] = "file";
    else if (tau) frame["tau"] = *tau;
    const auto start = std::chrono::steady_clock::now();
    Status ok = session.execute(load, ".");
    if (ok) ok = session.execute(frame, ".");
    const double prepare = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (ok) ok = session.execute({{"cmd", "auto"}, {"time_limit", time_limit}}, ".");
    const std::string name = part.path.filename().string();
    if (!ok) {
      std::printf("%-28s error: %s\n", name.c_str(), ok.error().message.c_str());
      continue;
    }
    const json r = session.report();
    const json& a = r.at("auto");
    const bool is_blocked = a.at("status") == "blocked";
    blocked += is_blocked;
    const std::string blocks = r.contains("blocks") ? std::to_string(r["blocks"]["count"].get<std::size_t>()) : "-";
    const std::string sj = r.contains("hex") ? fmt::format("{:.3f}", r["hex"]["min_scaled_jacobian"].get<double>()) : "-";
    std::printf("%-28s %-8s %7zu %6s %7s %7zu %7.1f %8.1f\n", name.c_str(), a["status"].get<std::string>().c_str(),
                a["sheets"].get<std::size_t>(), blocks.c_str(), sj.c_str(), a["tried"].get<std::size_t>(), prepare,
                a["seconds"].get<double>());
    if (!is_blocked && r.contains("validity")) {
      const json& v = r["validity"]["violations"];
      if (!v.empty()) std::printf("    %zu violations; first: %s\n", v.size(), v[0]["message"].get<std::string>().substr(0, 150).c_str());
      else if (r.contains("blocks") && !r["blocks"]["problems"].empty())
        std::printf("    valid; blocks: %s\n", r["blocks"]["problems"][0].get<std::string>().substr(0, 150).c_str());
    }
    std::fflush(stdout);
  }
  std::printf("blocked automatically: %d of %d parts (AlgoHex, automatic: 19 of 189 HexMe meshes with every feature right)\n",
              blocked, parts);
  return 0;
}
