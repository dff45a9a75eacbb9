// Singular graphs of the shared models (issue 17): per model and MBO diffusion time tau, the lines,
// points and loops, and the features too small to be lines of the part (SingularityOptions::
// spurious_*): short loops, short lines, boundary stubs, point pairs joined by 1-2 tets. "all" counts
// every feature, "kept" the ones left when the spurious ones are set aside (what sheets and zones see).
// Usage: bench_singularities [--tets N] [--tau T]... [MODEL...]   (default: every shared model, 30000
// tets, tau 1 4 16). Prints one line per model and tau, ending with the kept lines by valence (the
// topology compared across tet counts for issue 17's field stability).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/io/load_model.h"
#include "dualblock/singularity/singularity_graph.h"

using namespace dualblock;
namespace fs = std::filesystem;

namespace {

struct Counts {
  std::size_t lines = 0, points = 0, boundary_points = 0, loops = 0, short_lines = 0, short_loops = 0, stubs = 0,
              valence0 = 0, pairs = 0, spurious_lines = 0, spurious_points = 0;
  std::size_t kept_lines = 0, kept_points = 0, kept_loops = 0, kept_short = 0;
  std::map<int, std::size_t> kept_by_valence;  // the kept graph's topology, compared across tet counts
};

std::string valence_text(const Counts& c) {
  std::string text;
  for (const auto& [valence, n] : c.kept_by_valence) text += (text.empty() ? "" : " ") + std::to_string(n) + "xv" + std::to_string(valence);
  return text.empty() ? "-" : text;
}

Counts count(const SingularityGraph& g) {
  Counts c;
  c.lines = g.lines.size();
  c.points = g.points.size();
  for (const SingularPoint& p : g.points) {
    c.boundary_points += p.boundary;
    c.spurious_points += p.spurious;
    c.kept_points += !p.spurious;
  }
  for (const SingularLine& l : g.lines) {
    const bool loop = l.ends[0].kind == LineEnd::Kind::loop;
    const bool is_short = !loop && l.length < 3 * l.edge_length;
    c.loops += loop;
    c.short_loops += loop && l.tets.size() <= 5;
    c.short_lines += is_short;
    c.stubs += !loop && l.tets.size() <= 3 &&
               (l.ends[0].kind == LineEnd::Kind::boundary || l.ends[1].kind == LineEnd::Kind::boundary);
    c.valence0 += l.valence == 0;
    c.pairs += l.tets.size() <= 2 && l.ends[0].kind == LineEnd::Kind::point && l.ends[1].kind == LineEnd::Kind::point;
    c.spurious_lines += l.spurious;
    if (!l.spurious) {
      ++c.kept_lines;
      ++c.kept_by_valence[l.valence];
      c.kept_loops += loop;
      c.kept_short += is_short;
    }
  }
  return c;
}

std::vector<std::string> shared_models() {
  std::vector<std::string> out;
  for (const char* dir : {"/models/hexme", "/models/mambo/Simple", "/models/gmds"}) {
    std::vector<std::string> here;
    for (const auto& e : fs::directory_iterator(std::string(DUALBLOCK_SHARED_DIR) + dir)) {
      const std::string ext = e.path().extension().string();
      if (ext == ".geo" || ext == ".step" || ext == ".stp" || ext == ".vtk") here.push_back(e.path().string());
    }
    std::sort(here.begin(), here.end());
    out.insert(out.end(), here.begin(), here.end());
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t tets = 30000;
  std::vector<double> taus;
  std::vector<std::string> models;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--tets") && i + 1 < argc) tets = std::stoul(argv[++i]);
    else if (!std::strcmp(argv[i], "--tau") && i + 1 < argc) taus.push_back(std::stod(argv[++i]));
    else models.push_back(argv[i]);
  }
  if (taus.empty()) taus = {1, 4, 16};
  if (models.empty()) models = shared_models();
  std::printf("%-26s %7s %4s | %5s %4s %4s %5s %6s %6s %5s %4s %5s | %5s %5s | %5s %5s %5s %5s | %6s\n", "model", "tets", "tau",
              "lines", "pts", "bpts", "loops", "short", "sloops", "stubs", "v0", "pairs", "spurL", "spurP", "keptL", "keptP",
              "keptO", "kShrt", "secs");
  std::printf("  (then the kept lines by valence: N x vV)\n");
  for (const std::string& path : models) {
    LoadOptions load;
    load.target_tets = tets;
    auto model = load_model(path, load);
    if (!model) {
      std::printf("%-26s error: %s\n", fs::path(path).filename().c_str(), model.error().message.c_str());
      continue;
    }
    for (double tau : taus) {
      FrameFieldOptions options;
      options.tau_factor = tau;
      const auto start = std::chrono::steady_clock::now();
      auto field = generate_frame_field(model->mesh, model->geometry, options);
      if (!field) {
        std::printf("%-26s error: %s\n", fs::path(path).filename().c_str(), field.error().message.c_str());
        continue;
      }
      const Counts c = count(detect_singularities(model->mesh, field->field));
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::printf("%-26s %7zu %4g | %5zu %4zu %4zu %5zu %6zu %6zu %5zu %4zu %5zu | %5zu %5zu | %5zu %5zu %5zu %5zu | %6.1f  %s\n",
                  fs::path(path).filename().c_str(), model->mesh.num_tets(), tau, c.lines, c.points, c.boundary_points,
                  c.loops, c.short_lines, c.short_loops, c.stubs, c.valence0, c.pairs, c.spurious_lines, c.spurious_points,
                  c.kept_lines, c.kept_points, c.kept_loops, c.kept_short, secs, valence_text(c).c_str());
      std::fflush(stdout);
    }
  }
  return 0;
}
