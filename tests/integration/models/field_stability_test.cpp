// Issue 17: the singular graph's topology where the part's geometry fixes it does not change with the
// mesh: the same kept lines (by valence), points and loops at 30k, 60k, 100k and 150k tets (tau 16,
// the default). The shared models where it does not hold, and why, are in docs/mambo.md.
#include <gtest/gtest.h>

#include <map>

#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/io/load_model.h"
#include "dualblock/singularity/singularity_graph.h"
#include "support/temp_dir.h"

using namespace dualblock;
using dualblock::testing::shared_model;

namespace {

struct Topology {
  std::map<int, std::size_t> lines_by_valence;  // kept (not spurious) lines
  std::size_t points = 0, loops = 0;
  bool operator==(const Topology&) const = default;
};

std::string describe(const Topology& t) {
  std::string s;
  for (const auto& [valence, n] : t.lines_by_valence) s += std::to_string(n) + " lines of valence " + std::to_string(valence) + ", ";
  return s + std::to_string(t.points) + " points, " + std::to_string(t.loops) + " loops";
}

Topology topology_at(const std::filesystem::path& path, std::size_t tets) {
  LoadOptions load;
  load.target_tets = tets;
  auto model = load_model(path, load);
  EXPECT_TRUE(model.ok()) << (model.ok() ? "" : model.error().message);
  if (!model.ok()) return {};
  auto field = generate_frame_field(model->mesh, model->geometry, FrameFieldOptions{});
  EXPECT_TRUE(field.ok()) << (field.ok() ? "" : field.error().message);
  if (!field.ok()) return {};
  const SingularityGraph graph = detect_singularities(model->mesh, field->field);
  Topology t;
  for (const SingularLine& l : graph.lines)
    if (!l.spurious) {
      ++t.lines_by_valence[l.valence];
      t.loops += l.ends[0].kind == LineEnd::Kind::loop;
    }
  for (const SingularPoint& p : graph.points) t.points += !p.spurious;
  return t;
}

class FieldStability : public ::testing::TestWithParam<std::tuple<std::string, std::size_t, std::size_t, std::size_t>> {};

// Model, and the lines of valence 3 and 5 it has at every size.
TEST_P(FieldStability, SameSingularGraphAt30kTo150kTets) {
  const auto& [name, valence3, valence5, points] = GetParam();
  const auto path = shared_model(name);
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  Topology expected;
  if (valence3) expected.lines_by_valence[3] = valence3;
  if (valence5) expected.lines_by_valence[5] = valence5;
  expected.points = points;
  for (std::size_t tets : {30000, 60000, 100000, 150000}) {
    const Topology t = topology_at(path, tets);
    EXPECT_EQ(t, expected) << name << " at " << tets << " tets: " << describe(t) << " (expected " << describe(expected) << ")";
  }
}

std::string model_name(const ::testing::TestParamInfo<FieldStability::ParamType>& info) {
  std::string name = std::filesystem::path(std::get<0>(info.param)).stem().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(SharedModels, FieldStability,
                         ::testing::Values(std::make_tuple("hexme/s15o_cylinder.stp", 4, 0, 0),
                                           std::make_tuple("hexme/s09o_bridge.step", 0, 2, 0),
                                           std::make_tuple("mambo/Simple/S7.step", 0, 4, 0),
                                           std::make_tuple("hexme/i18o_s22.step", 0, 10, 0)),
                         model_name);

}  // namespace
