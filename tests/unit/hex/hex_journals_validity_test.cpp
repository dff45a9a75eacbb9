// Issue 15: the hex meshes of the committed journals are valid at every resolution, checked by
// VTK's vtkMeshQuality (Verdict's scaled Jacobian) on the exported VTU. Each journal is replayed once
// (without its own hex and export lines) and meshed at several resolutions.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "dualblock/hex/block_angles.h"
#include "dualblock/session/session.h"
#include "support/external_tools.h"
#include "support/temp_dir.h"

using namespace dualblock;
using dualblock::testing::parse_keys;
using dualblock::testing::run_command;
using dualblock::testing::TempDir;
using nlohmann::json;

namespace {

// Hexes VTK finds inverted (quality <= 0), the blocks they are in, and the lowest quality.
constexpr const char* kInvertedCheck = R"(import sys
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
from vtkmodules.vtkFiltersVerdict import vtkMeshQuality
r = vtkXMLUnstructuredGridReader()
r.SetFileName(sys.argv[1])
r.Update()
g = r.GetOutput()
q = vtkMeshQuality()
q.SetInputData(g)
q.SetHexQualityMeasureToScaledJacobian()
q.Update()
quality = q.GetOutput().GetCellData().GetArray("Quality")
block = g.GetCellData().GetArray("block")
n = g.GetNumberOfCells()
bad = [c for c in range(n) if quality.GetValue(c) <= 0]
print("hexahedra=%d" % sum(1 for c in range(n) if g.GetCellType(c) == 12))
print("inverted=%d" % len(bad))
print("inverted_blocks=%s" % ",".join(sorted(set(str(int(block.GetValue(c))) for c in bad))))
print("min_quality=%.17g" % min(quality.GetValue(c) for c in range(n)))
)";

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

// Meshes at each resolution: 0 inverted hexes by VTK (and by the report), boundary nodes on the
// geometry. Where find_flat_block_angles names blocks (no valid mesh exists at every resolution),
// the resolutions in `fine` may keep inverted hexes, but only in those blocks.
void expect_valid(const std::filesystem::path& journal, const std::vector<json>& resolutions, const std::vector<json>& fine = {}) {
  Session session;
  if (!replay(session, journal)) GTEST_SKIP() << "the model of " << journal << " is not there";
  ASSERT_NE(session.blocks(), nullptr);
  // A journal whose blocks leave gaps (S40 today, docs/mambo.md) gets no hex mesh: `hex` refuses it.
  if (!session.blocks()->blocks.conforming) GTEST_SKIP() << journal << ": the blocks are not conforming, no hex mesh";
  std::set<std::string> flat_blocks;
  for (const auto& p : find_flat_block_angles(session.blocks()->blocks)) flat_blocks.insert(std::to_string(p.block));
  TempDir dir;
  const auto script = dir.write("inverted.py", kInvertedCheck);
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
    const std::string context = journal.filename().string() + " " + resolution.dump() + ": " + std::to_string(hex.mesh.hexes.size()) +
                                " hexes, min quality " + keys.at("min_quality") + ", inverted in blocks " + keys.at("inverted_blocks");
    EXPECT_EQ(std::stoul(keys.at("inverted")), hex.quality.inverted) << context;
    if (!may_fold || flat_blocks.empty()) {
      EXPECT_EQ(keys.at("inverted"), "0") << context;
      EXPECT_GT(std::stod(keys.at("min_quality")), 0.0) << context;
    } else {
      std::stringstream blocks(keys.at("inverted_blocks"));
      for (std::string b; std::getline(blocks, b, ',');) EXPECT_TRUE(flat_blocks.count(b)) << context << ": block " << b;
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
TEST(HexJournalsValidity, LBlock5Sheets) { expect_valid(kE2e / "l_block_5_sheets.jsonl", kCoarseAndCells8); }
TEST(HexJournalsValidity, Demo) {
  expect_valid(std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / ".." / "data" / "demo" / "demo.jsonl", kCoarseAndCells8);
}
// S7 also at cells 14 (98,784 hexes): its blocks 30 and 31 have flat angles (find_flat_block_angles).
TEST(HexJournalsValidity, MamboS7) { expect_valid(kE2e / "mambo" / "S7.jsonl", kCoarseAndCells8, {json{{"cells", 14}}}); }
// Skipped while its blocks leave gaps.
TEST(HexJournalsValidity, MamboS40) { expect_valid(kE2e / "mambo" / "S40.jsonl", kCoarseAndCells8); }
TEST(HexJournalsValidity, MamboI11oS1) { expect_valid(kE2e / "mambo" / "i11o_s1.jsonl", kCoarseAndCells8); }
TEST(HexJournalsValidity, MamboI18oS22) { expect_valid(kE2e / "mambo" / "i18o_s22.jsonl", kCoarseAndCells8); }

}  // namespace
