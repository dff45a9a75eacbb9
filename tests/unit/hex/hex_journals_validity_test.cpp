// Issue 15: the hex meshes of the committed journals are valid at every resolution, checked by
// VTK's vtkMeshQuality (Verdict's scaled Jacobian) on the exported VTU. Each journal is replayed once
// (without its own hex and export lines) and meshed at several resolutions.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <fstream>
#include <set>

#include "dualblock/hex/block_angles.h"
#include "dualblock/hex/hex_quality.h"
#include "dualblock/session/session.h"
#include "support/external_tools.h"
#include "support/temp_dir.h"

using namespace dualblock;
using dualblock::testing::parse_keys;
using dualblock::testing::run_command;
using dualblock::testing::TempDir;
using nlohmann::json;

namespace {

const std::filesystem::path kE2e = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / "e2e";

// Replays the journal's commands but its hex and export lines; false when its model is not there.
bool replay(Session& session, const std::filesystem::path& journal) {
  std::ifstream in(journal);
  EXPECT_TRUE(in) << journal;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const json command = json::parse(line);
    const std::string cmd = command.at("cmd");
    if (cmd == "hex" || cmd == "export") continue;
    if (cmd == "load" && !std::filesystem::exists(journal.parent_path() / command.at("path").get<std::string>())) return false;
    const Status ok = session.execute(command, journal.parent_path());
    EXPECT_TRUE(ok.ok()) << journal << ": " << line << ": " << (ok.ok() ? "" : ok.error().message);
    if (!ok.ok()) return false;
  }
  return true;
}

// The "tets" of the journal's load line.
double journal_load_tets(const std::filesystem::path& journal) {
  std::ifstream in(journal);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const json command = json::parse(line);
    if (command.at("cmd") == "load") return command.at("tets").get<double>();
  }
  ADD_FAILURE() << journal << " has no load line";
  return 0;
}

// Meshes at each resolution: 0 inverted hexes by VTK's Verdict (and the same count in the report),
// boundary nodes on the geometry. Where find_flat_block_angles names blocks (no valid mesh exists at
// every resolution), the resolutions in `fine` may keep inverted hexes, but only in those blocks
// (the report's per-hex values say which, VTK's count agreeing).
// `tets_scale` replays the journal on a mesh with that many times its tets (`dualblock run --tets-scale`).
void expect_valid(const std::filesystem::path& journal, const std::vector<json>& resolutions, const std::vector<json>& fine = {},
                  std::optional<double> tets_scale = {}) {
  SessionOptions options;
  options.load_tets_scale = tets_scale;
  Session session(options);
  if (!replay(session, journal)) GTEST_SKIP() << "the model of " << journal << " is not there";
  if (tets_scale) {
    // The mesh has about scale times the journal's tets (gmsh's count is within 20% of the target).
    const double asked = *tets_scale * journal_load_tets(journal);
    const double got = static_cast<double>(session.model()->mesh.num_tets());
    EXPECT_GT(got, 0.8 * asked) << journal;
    EXPECT_LT(got, 1.25 * asked) << journal;
  }
  if (session.blocks() == nullptr && !session.execute(json{{"cmd", "blocks"}}, journal.parent_path()).ok())
    GTEST_SKIP() << journal << ": blocks refuses its zones, no hex mesh";
  ASSERT_NE(session.blocks(), nullptr);
  // A journal whose blocks leave gaps (S40 today, docs/mambo.md) gets no hex mesh: `hex` refuses it.
  if (!session.blocks()->blocks.conforming) GTEST_SKIP() << journal << ": the blocks are not conforming, no hex mesh";
  std::set<std::string> flat_blocks;
  for (const auto& p : find_flat_block_angles(session.blocks()->blocks)) flat_blocks.insert(std::to_string(p.block));
  TempDir dir;
  const auto script = dir.write("verdict.py", dualblock::testing::kVtkVerdictSummary);
  auto mesh_at = [&](const json& resolution, bool may_fold) {
    json command = resolution;
    command["cmd"] = "hex";
    ASSERT_TRUE(session.execute(command, dir.path()).ok()) << journal << " " << resolution.dump();
    ASSERT_TRUE(session.execute(json{{"cmd", "export"}, {"path", "mesh.vtu"}}, dir.path()).ok());
    const auto r = run_command("/usr/bin/python3 " + script.string() + " " + (dir.path() / "mesh.vtu").string());
    ASSERT_EQ(r.status, 0) << "python3-vtk9 is needed (scripts/setup installs it): " << r.output;
    const auto keys = parse_keys(r.output);
    const HexStage& hex = *session.hex();
    EXPECT_EQ(std::stoul(keys.at("hexahedra")), hex.mesh.hexes.size());
    const json report = session.report().at("hex");
    const json& optimisation = report.at("optimisation");
    EXPECT_EQ(optimisation.at("optimised"), true);
    EXPECT_EQ(optimisation.at("block_angle_problems").size(), find_flat_block_angles(session.blocks()->blocks).size());
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3& p : hex.mesh.points)
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
    const double size = norm(hi - lo);
    EXPECT_LT(hex.quality.max_boundary_distance, 1e-6 * size) << journal << " " << resolution.dump();
    std::set<std::string> folded;
    for (std::size_t h = 0; h < hex.mesh.hexes.size(); ++h)
      if (hex.quality.scaled_jacobian[h] <= 0 || hex.quality.scaled_jacobian[h] >= kDegenerateScaledJacobian)
        folded.insert(std::to_string(hex.mesh.hex_block[h]));
    std::string folded_text;
    for (const auto& b : folded) folded_text += (folded_text.empty() ? "" : ",") + b;
    const std::string context = journal.filename().string() + (tets_scale ? fmt::format(" at {:g}x tets", *tets_scale) : "") +
                                " " + resolution.dump() + ": " + std::to_string(session.model()->mesh.num_tets()) + " tets, " + std::to_string(hex.mesh.hexes.size()) +
                                " hexes, min quality " + keys.at("min_sj") + ", inverted " + keys.at("inverted") +
                                " in blocks " + folded_text;
    EXPECT_EQ(std::stoul(keys.at("inverted")), hex.quality.inverted) << context;
    if (!may_fold || flat_blocks.empty()) {
      EXPECT_EQ(keys.at("inverted"), "0") << context;
      EXPECT_GT(std::stod(keys.at("min_sj")), 0.0) << context;
    } else {
      for (const auto& b : folded) EXPECT_TRUE(flat_blocks.count(b)) << context << ": block " << b;
    }
    std::cout << "[ quality  ] " << context << "\n";

  };
  for (const json& r : resolutions) mesh_at(r, false);
  for (const json& r : fine) mesh_at(r, true);
}

const std::vector<json> kCoarseAndCells8 = {json{{"cells", 3}}, json{{"cells", 8}}};

TEST(HexJournalsValidity, Cube3Sheets) { expect_valid(kE2e / "cube_3_sheets.jsonl", kCoarseAndCells8); }
TEST(HexJournalsValidity, Cube6Sheets) { expect_valid(kE2e / "cube_6_sheets.jsonl", kCoarseAndCells8); }
TEST(HexJournalsValidity, CylinderOGrid) { expect_valid(kE2e / "cylinder_ogrid.jsonl", kCoarseAndCells8); }
TEST(HexJournalsValidity, CylinderRule5) { expect_valid(kE2e / "cylinder_rule5.jsonl", kCoarseAndCells8); }
TEST(HexJournalsValidity, LBlock5Sheets) { expect_valid(kE2e / "l_block_5_sheets.jsonl", kCoarseAndCells8); }
TEST(HexJournalsValidity, RoundedCubeOGrid) { expect_valid(kE2e / "rounded_cube_ogrid.jsonl", kCoarseAndCells8); }
// The demo also at cells 29 (4 blocks, 97,556 hexes).
TEST(HexJournalsValidity, Demo) {
  std::vector<json> r = kCoarseAndCells8;
  r.push_back(json{{"cells", 29}});
  expect_valid(std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / ".." / "data" / "demo" / "demo.jsonl", r);
}
// S7 also at cells 14 (98,784 hexes), valid although its blocks 30 and 31 have flat angles
// (find_flat_block_angles): finer meshes may fold there.
TEST(HexJournalsValidity, MamboS7) {
  std::vector<json> r = kCoarseAndCells8;
  r.push_back(json{{"cells", 14}});
  expect_valid(kE2e / "mambo" / "S7.jsonl", r);
}
// Skipped while its blocks leave gaps.
TEST(HexJournalsValidity, MamboS40) { expect_valid(kE2e / "mambo" / "S40.jsonl", kCoarseAndCells8); }
TEST(HexJournalsValidity, MamboI11oS1) { expect_valid(kE2e / "mambo" / "i11o_s1.jsonl", kCoarseAndCells8); }
TEST(HexJournalsValidity, MamboI18oS22) { expect_valid(kE2e / "mambo" / "i18o_s22.jsonl", kCoarseAndCells8); }

// Journal stability: each journal that blocks, replayed at half and twice its tets, still gives a
// valid, conforming structure (replay and `blocks` succeed) and a hex mesh at cells 8 with 0 inverted
// hexes by Verdict. i11o_s1 (both) and i18o_s22 (half) do not: docs/mambo.md says why.
const std::vector<json> kCells8 = {json{{"cells", 8}}};
const std::filesystem::path kDemo = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / ".." / "data" / "demo" / "demo.jsonl";

class JournalAtTetScale : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

TEST_P(JournalAtTetScale, StaysValidWithNoInvertedHex) {
  const auto& [journal, scale] = GetParam();
  const std::filesystem::path path = journal == "demo" ? kDemo : kE2e / (journal + ".jsonl");
  expect_valid(path, kCells8, {}, scale);
}

std::string scale_name(const ::testing::TestParamInfo<JournalAtTetScale::ParamType>& info) {
  std::string name = std::get<0>(info.param) + (std::get<1>(info.param) < 1 ? "_half" : "_double");
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(HalfAndDouble, JournalAtTetScale,
                         ::testing::Combine(::testing::Values("cube_3_sheets", "cube_6_sheets", "cylinder_ogrid",
                                                              "l_block_5_sheets", "rounded_cube_ogrid", "demo", "mambo/S7"),
                                            ::testing::Values(0.5, 2.0)),
                         scale_name);
INSTANTIATE_TEST_SUITE_P(DoubleOnly, JournalAtTetScale,
                         ::testing::Combine(::testing::Values("mambo/i18o_s22"), ::testing::Values(2.0)), scale_name);

}  // namespace
