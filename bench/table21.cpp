// The paper's Table 21 (its "Figure 21" statistics) on our MAMBO journals (issue 9).
// Usage: bench_table21 [--smoke] [JOURNAL...]
//   default: every tests/e2e/mambo/*.jsonl; --smoke: only the journal whose load asks for the fewest tets.
// Each journal runs through a Session as `dualblock run` does; a journal that stops early (a part that
// could not be blocked, see docs/mambo.md) still prints what it reached, "-" for the rest.
// Printed per journal: |T|, sheets, dual zones, blocks, per-sheet time (avg/min/max), validity, block,
// hex, frame-field and gmsh meshing times, next to the paper's row for the same model, with ratios.
// Figures only: nothing here asserts a time.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dualblock/session/session.h"

using namespace dualblock;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// The paper's row: |T|, sheets, zones, blocks, sheet avg/min/max, validity, blocks (seconds).
struct PaperRow {
  double tets, sheets, zones, blocks, avg, min, max, validity, block_time;
};
const std::map<std::string, PaperRow>& paper() {
  static const std::map<std::string, PaperRow> rows = {
      {"S7", {134494, 13, 96, 51, 0.5727, 0.28, 1.56, 0.41, 3.91}},
      {"S34", {122399, 10, 51, 17, 0.6144, 0.11, 1.46, 0.31, 1.73}},
      {"S40", {414542, 23, 164, 74, 2.1820, 0.48, 9.01, 1.24, 7.26}},
  };
  return rows;
}

// The tets a journal's load command asks for (0 when none).
std::size_t requested_tets(const fs::path& journal) {
  std::ifstream in(journal);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const json cmd = json::parse(line, nullptr, false);
    if (cmd.is_object() && cmd.value("cmd", "") == "load") return cmd.value("tets", std::size_t{0});
  }
  return 0;
}

std::optional<double> number(const json& j, const std::string& a, const std::string& b) {
  if (!j.contains(a) || !j.at(a).is_object() || !j.at(a).contains(b) || !j.at(a).at(b).is_number()) return std::nullopt;
  return j.at(a).at(b).get<double>();
}

std::string fmt_num(std::optional<double> v, const char* f = "%.3f") {
  if (!v) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, *v);
  return buf;
}

std::string ratio(std::optional<double> ours, std::optional<double> theirs) {
  if (!ours || !theirs || *theirs == 0) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", *ours / *theirs);
  return buf;
}

void print_row(const char* who, const std::vector<std::string>& cells) {
  std::printf("  %-7s", who);
  for (const std::string& c : cells) std::printf(" %9s", c.c_str());
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  bool smoke = false;
  std::vector<fs::path> journals;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--smoke") smoke = true;
    else journals.emplace_back(a);
  }
  if (journals.empty()) {
    const fs::path dir = fs::path(DUALBLOCK_SOURCE_DIR) / "tests" / "e2e" / "mambo";
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".jsonl") journals.push_back(e.path());
    std::sort(journals.begin(), journals.end());
  }
  if (journals.empty()) {
    std::fprintf(stderr, "error: no journal\n");
    return 2;
  }
  if (smoke) {
    const auto smallest = std::min_element(journals.begin(), journals.end(), [](const fs::path& a, const fs::path& b) {
      return requested_tets(a) < requested_tets(b);
    });
    journals = {*smallest};
  }
  std::printf("Table 21: ours vs the paper (times in seconds; ratio = ours / paper)\n");
  std::printf("  %-7s %9s %9s %9s %9s %9s %9s %9s %9s %9s %9s %9s %9s\n", "", "|T|", "sheets", "zones", "blocks",
              "sh_avg", "sh_min", "sh_max", "validity", "blocks_s", "hex_s", "frame_s", "gmsh_s");
  int failures = 0;
  for (const fs::path& journal : journals) {
    Session session;
    const JournalRunResult result = run_journal(session, journal);
    const json r = session.report();
    const std::string name = journal.stem().string();
    std::printf("%s%s\n", name.c_str(),
                result.status.ok() ? "" : ("  (stopped: " + result.status.error().message + ")").c_str());
    if (!r.contains("mesh")) {
      ++failures;
      continue;
    }
    std::optional<double> n_sheets, avg, mn, mx;
    if (r.contains("sheets") && !r.at("sheets").empty()) {
      double sum = 0, lo = 1e300, hi = 0;
      for (const json& s : r.at("sheets")) {
        const double t = s.at("time_ms").get<double>() / 1000.0;
        sum += t, lo = std::min(lo, t), hi = std::max(hi, t);
      }
      n_sheets = static_cast<double>(r.at("sheets").size());
      avg = sum / *n_sheets, mn = lo, mx = hi;
    }
    const auto tets = number(r, "mesh", "tets");
    const auto zones = number(r, "validity", "dual_zones");
    const auto blocks = number(r, "blocks", "count");
    const auto t_check = number(r, "timings_s", "check");
    const auto t_blocks = number(r, "timings_s", "blocks");
    const auto t_hex = number(r, "timings_s", "hex");
    const auto t_frame = number(r, "timings_s", "frame");
    const auto t_mesh = number(r, "timings_s", "mesh");
    print_row("ours", {fmt_num(tets, "%.0f"), fmt_num(n_sheets, "%.0f"), fmt_num(zones, "%.0f"), fmt_num(blocks, "%.0f"),
                       fmt_num(avg, "%.4f"), fmt_num(mn, "%.4f"), fmt_num(mx, "%.4f"), fmt_num(t_check, "%.4f"),
                       fmt_num(t_blocks, "%.4f"), fmt_num(t_hex, "%.3f"), fmt_num(t_frame, "%.3f"), fmt_num(t_mesh, "%.3f")});
    const auto row = paper().find(name);
    if (row == paper().end()) {
      print_row("paper", {"(not in the paper's table)"});
    } else {
      const PaperRow& p = row->second;
      print_row("paper", {fmt_num(p.tets, "%.0f"), fmt_num(p.sheets, "%.0f"), fmt_num(p.zones, "%.0f"),
                          fmt_num(p.blocks, "%.0f"), fmt_num(p.avg, "%.4f"), fmt_num(p.min, "%.4f"),
                          fmt_num(p.max, "%.4f"), fmt_num(p.validity, "%.4f"), fmt_num(p.block_time, "%.4f"), "-", "-",
                          "-"});
      print_row("ratio", {ratio(tets, p.tets), ratio(n_sheets, p.sheets), ratio(zones, p.zones),
                          ratio(blocks, p.blocks), ratio(avg, p.avg), ratio(mn, p.min), ratio(mx, p.max),
                          ratio(t_check, p.validity), ratio(t_blocks, p.block_time), "-", "-", "-"});
    }
    // Facts the table's counts depend on.
    std::string verdict = "valid: ";
    verdict += r.contains("validity") ? (r.at("validity").at("valid").get<bool>() ? "yes" : "no") : "-";
    verdict += ", conforming: ";
    verdict += r.contains("blocks") ? (r.at("blocks").at("conforming").get<bool>() ? "yes" : "no") : "-";
    if (r.contains("hex"))
      verdict += ", hexes: " + fmt_num(r.at("hex").at("cells").get<double>(), "%.0f") +
                 ", inverted: " + fmt_num(r.at("hex").at("inverted").get<double>(), "%.0f") +
                 ", min SJ: " + fmt_num(r.at("hex").at("min_scaled_jacobian").get<double>(), "%.3f");
    std::printf("  %s\n", verdict.c_str());
    std::fflush(stdout);
  }
  std::printf("paper: sheet/validity/block times on \"a standard desktop computer\"; it gives no frame, hex or gmsh time\n");
  return failures == 0 ? 0 : 3;
}
