// The committed journals under tests/e2e, run through a Session as `dualblock run` does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "dualblock/session/session.h"

using namespace dualblock;
using nlohmann::json;

namespace {

json run(const std::string& name) {
  Session session;
  const auto path = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / "e2e" / name;
  const JournalRunResult result = run_journal(session, path);
  EXPECT_TRUE(result.status.ok()) << (result.status.ok() ? "" : result.status.error().message);
  return session.report();
}

std::vector<int> rules(const json& report) {
  std::vector<int> out;
  for (const auto& v : report.at("validity").at("violations")) out.push_back(v.at("rule"));
  return out;
}

TEST(Journals, CubeThreeSheetsGiveOneBlockOnTheCorners) {
  const json r = run("cube_3_sheets.jsonl");
  ASSERT_EQ(r.at("sheets").size(), 3u);
  for (const auto& s : r.at("sheets")) EXPECT_EQ(s.at("status"), "closed");
  // Each sheet is the plane through its pick normal to its axis: its bbox is flat along the axis and
  // spans the cube across it.
  for (int axis = 0; axis < 3; ++axis) {
    const json& s = r.at("sheets")[axis];
    const auto box = s.at("bbox").get<std::vector<double>>();
    const auto normal = s.at("start").at("normal").get<std::vector<double>>();
    ASSERT_EQ(box.size(), 6u);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(std::abs(normal[k]), k == axis ? 1.0 : 0.0, 1e-6) << "sheet " << axis + 1;
      if (k == axis) {
        EXPECT_LT(box[k + 3] - box[k], 1e-6) << "sheet " << axis + 1;
      } else {
        EXPECT_NEAR(box[k], 0.0, 1e-9) << "sheet " << axis + 1;
        EXPECT_NEAR(box[k + 3], 1.0, 1e-9) << "sheet " << axis + 1;
      }
    }
  }
  EXPECT_EQ(r.at("validity").at("valid"), true);
  EXPECT_EQ(r.at("validity").at("dual_zones"), 8);
  EXPECT_EQ(r.at("blocks").at("count"), 1);
  EXPECT_EQ(r.at("blocks").at("nodes"), 8);
  EXPECT_EQ(r.at("blocks").at("conforming"), true);
  EXPECT_NEAR(r.at("blocks").at("min_corner_jacobian").get<double>(), 1.0, 1e-9);  // nodes on the corners
}

TEST(Journals, CubeSixSheetsGiveEightConformingBlocks) {
  const json r = run("cube_6_sheets.jsonl");
  EXPECT_EQ(r.at("validity").at("valid"), true);
  EXPECT_EQ(r.at("validity").at("dual_zones"), 27);
  EXPECT_EQ(r.at("blocks").at("count"), 8);
  EXPECT_EQ(r.at("blocks").at("nodes"), 27);
  EXPECT_EQ(r.at("blocks").at("faces"), 36);
  EXPECT_EQ(r.at("blocks").at("boundary_faces"), 24);
  EXPECT_EQ(r.at("blocks").at("conforming"), true);
  // One node per zone (the 8 corner zones' on the cube's corners), 8 of them per block.
  const json& nodes = r.at("blocks").at("node_list");
  ASSERT_EQ(nodes.size(), 27u);
  std::size_t on_vertex = 0;
  for (const json& n : nodes) on_vertex += n.at("on") == "vertex";
  EXPECT_EQ(on_vertex, 8u);
  ASSERT_EQ(r.at("blocks").at("block_list").size(), 8u);
  for (const json& b : r.at("blocks").at("block_list")) {
    const auto ids = b.at("nodes").get<std::vector<std::uint32_t>>();
    EXPECT_EQ(std::set<std::uint32_t>(ids.begin(), ids.end()).size(), 8u);
    for (std::uint32_t id : ids) EXPECT_EQ(nodes[id].at("zone"), id);
  }
}

TEST(Journals, CubeTwoSheetsBreakRulesOneAndTwo) {
  const json r = run("cube_2_sheets.jsonl");
  EXPECT_EQ(r.at("validity").at("valid"), false);
  EXPECT_EQ(r.at("validity").at("dual_zones"), 4);
  const auto found = rules(r);
  EXPECT_EQ(std::count(found.begin(), found.end(), 1), 1);
  EXPECT_EQ(std::count(found.begin(), found.end(), 2), 4);
  for (const auto& v : r.at("validity").at("violations"))
    if (v.at("rule") == 2) {
      EXPECT_EQ(v.at("entities").size(), 2u);  // the two corner vertices of the zone
      EXPECT_NE(v.at("message").get<std::string>().find("add a sheet between them"), std::string::npos);
    }
}

TEST(Journals, LBlockFiveSheetsGiveThreeBlocks) {
  const json r = run("l_block_5_sheets.jsonl");
  EXPECT_EQ(r.at("validity").at("valid"), true);
  EXPECT_EQ(r.at("validity").at("dual_zones"), 16);
  EXPECT_EQ(r.at("blocks").at("count"), 3);
  EXPECT_EQ(r.at("blocks").at("nodes"), 16);
  EXPECT_EQ(r.at("blocks").at("conforming"), true);
  EXPECT_GT(r.at("blocks").at("min_corner_jacobian").get<double>(), 0.9);
}

TEST(Journals, CylinderOGridGivesFiveConformingBlocks) {
  Session session;
  const auto path = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / "e2e" / "cylinder_ogrid.jsonl";
  const JournalRunResult result = run_journal(session, path);
  ASSERT_TRUE(result.status.ok()) << result.status.error().message;
  const json r = session.report();
  EXPECT_EQ(r.at("singularity").at("lines"), 4);
  EXPECT_EQ(r.at("validity").at("valid"), true);
  EXPECT_EQ(r.at("validity").at("dual_zones"), 16);
  EXPECT_EQ(r.at("blocks").at("count"), 5);
  EXPECT_EQ(r.at("blocks").at("nodes"), 16);
  EXPECT_EQ(r.at("blocks").at("conforming"), true);
  EXPECT_GT(r.at("blocks").at("min_corner_jacobian").get<double>(), 0.0);
  // The tube (sheet 1) meets each axial sheet (2, 3) twice: two dual nodes with the same label,
  // told apart by the distance rule.
  const DualStructure& dual = session.check()->dual;
  ASSERT_EQ(dual.nodes.size(), 5u);
  std::map<std::array<std::uint32_t, 3>, int> meetings;
  for (const DualNode& node : dual.nodes) ++meetings[{node.label[0].sheet, node.label[1].sheet, node.label[2].sheet}];
  EXPECT_EQ(meetings[(std::array<std::uint32_t, 3>{1, 2, 4})], 2);
  EXPECT_EQ(meetings[(std::array<std::uint32_t, 3>{1, 3, 4})], 2);
  EXPECT_EQ(meetings[(std::array<std::uint32_t, 3>{2, 3, 4})], 1);
  // Eight zones inside the tube (each crossed by at most one line), eight between it and the wall.
  std::size_t inner = 0;
  for (const DualZone& zone : dual.zones) {
    EXPECT_LE(zone.lines.size(), 1u);
    const double r_centre = std::hypot(zone.centre[0], zone.centre[1]);
    if (r_centre < 8.0) ++inner;
  }
  EXPECT_EQ(inner, 8u);
  // Every block has a distinct set of 8 zones.
  std::set<std::array<std::uint32_t, 8>> distinct;
  for (const Block& b : session.blocks()->blocks.blocks) {
    auto nodes = b.nodes;
    std::sort(nodes.begin(), nodes.end());
    EXPECT_EQ(std::unique(nodes.begin(), nodes.end()), nodes.end());
    distinct.insert(nodes);
  }
  EXPECT_EQ(distinct.size(), 5u);
}

TEST(Journals, ASheetStoppedAtASingularLineBreaksRuleEight) {
  Session session;
  const auto cylinder = std::filesystem::path(DUALBLOCK_SHARED_DIR) / "models" / "hexme" / "s15o_cylinder.stp";
  ASSERT_TRUE(session.execute(json{{"cmd", "load"}, {"path", cylinder.string()}, {"tets", 30000}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "frame"}}, ".").ok());
  // The plane x + y = 8 runs into the valence-3 lines at (8, 0) and (0, 8): the sheet stops there.
  ASSERT_TRUE(session.execute(json{{"cmd", "sheet"}, {"at", {4.1, 4, 15.2}}, {"dir", {1, 1, 0}}}, ".").ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "check"}}, ".").ok());
  const json r = session.report();
  ASSERT_EQ(r.at("sheets")[0].at("status"), "stopped");
  std::size_t found = 0;
  for (const json& v : r.at("validity").at("violations"))
    if (v.at("rule") == 8) {
      ++found;
      EXPECT_EQ(v.at("entities")[0].at("id"), 1);
      const std::string message = v.at("message");
      EXPECT_NE(message.find("sheet 1 ends inside the part (front stopped at singular line"), std::string::npos) << message;
    }
  EXPECT_EQ(found, 1u);
  EXPECT_EQ(r.at("validity").at("valid"), false);
}

TEST(Journals, ZonesCrossedByTwoLinesBreakRuleFive) {
  const json r = run("cylinder_rule5.jsonl");
  EXPECT_EQ(r.at("singularity").at("lines"), 4);
  EXPECT_EQ(r.at("validity").at("valid"), false);
  // The axial sheet crosses the lateral boundary sheet and a cap sheet twice, on the two sides of
  // the cylinder, with no sheet between the crossings: both would be one block (rule 10, per cap).
  json violations = json::array();
  std::size_t twice = 0;
  for (const json& v : r.at("validity").at("violations")) {
    if (v.at("rule") == 5) violations.push_back(v);
    if (v.at("rule") != 10) continue;
    ++twice;
    EXPECT_NE(v.at("message").get<std::string>().find("crossing twice"), std::string::npos) << v.at("message");
    EXPECT_EQ(v.at("zones").size(), 8u);
  }
  EXPECT_EQ(twice, 2u);
  EXPECT_EQ(r.at("validity").at("violations").size(), 4u);
  ASSERT_EQ(violations.size(), 2u);
  std::set<std::uint32_t> lines;
  for (const json& v : violations) {
    ASSERT_EQ(v.at("zones").size(), 1u);
    ASSERT_EQ(v.at("entities").size(), 2u);
    for (const json& e : v.at("entities")) {
      EXPECT_EQ(e.at("kind"), "singular_line");
      lines.insert(e.at("id").get<std::uint32_t>());
      // Both lines named in the message.
      EXPECT_NE(v.at("message").get<std::string>().find(std::to_string(e.at("id").get<int>())), std::string::npos);
    }
    EXPECT_NE(v.at("message").get<std::string>().find("add a sheet between them"), std::string::npos);
    // The location is inside the part, away from the lateral surface (an in-volume zone).
    const double x = v.at("at")[0], y = v.at("at")[1], z = v.at("at")[2];
    EXPECT_LT(std::hypot(x, y), 8.5);
    EXPECT_GT(z, 1.0);
    EXPECT_LT(z, 29.0);
  }
  EXPECT_EQ(lines, (std::set<std::uint32_t>{0, 1, 2, 3}));  // each line in one of the two zones
}


TEST(Journals, SheetsSideBySideAreNamedByCheckAndBlocks) {
  // Two x sheets 0.09 apart (1.5 edges) do not cross: the dual node they seem to make with a third
  // sheet fails. `check` finds it (it used to call this valid and let `blocks` fail) and names the
  // pair; `blocks` refuses with the same reason.
  Session session;
  const auto dir = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / "models";
  for (const json& cmd : {json{{"cmd", "load"}, {"path", "cube.geo"}, {"tets", 20000}}, json{{"cmd", "frame"}},
                          json{{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {1, 0, 0}}},
                          json{{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {0, 1, 0}}},
                          json{{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {0, 0, 1}}},
                          json{{"cmd", "sheet"}, {"at", {0.56, 0.3, 0.3}}, {"dir", {1, 0, 0}}}, json{{"cmd", "check"}}}) {
    const Status s = session.execute(cmd, dir);
    ASSERT_TRUE(s.ok()) << cmd.dump() << ": " << s.error().message;
  }
  const json validity = session.report().at("validity");
  EXPECT_EQ(validity.at("valid"), false);
  std::size_t named = 0;
  for (const json& v : validity.at("violations")) {
    EXPECT_EQ(v.at("rule"), 9) << v.at("message");
    const std::string message = v.at("message");
    if (message.find("sheets 1 and 4 run parallel (0.0 deg)") != std::string::npos) ++named;
  }
  EXPECT_GE(named, 1u);
  const Status blocks = session.execute({{"cmd", "blocks"}}, dir);
  ASSERT_FALSE(blocks.ok());
  EXPECT_NE(blocks.error().message.find("sheets 1 and 4 run parallel (0.0 deg)"), std::string::npos) << blocks.error().message;
}


TEST(Journals, ASheetGrazingCornersIsWarnedAbout) {
  // The plane x = 0.008 runs an eighth of an edge from the four corners of the face x = 0.
  Session session;
  const auto dir = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / "models";
  for (const json& cmd : {json{{"cmd", "load"}, {"path", "cube.geo"}, {"tets", 20000}}, json{{"cmd", "frame"}},
                          json{{"cmd", "plane_sheet"}, {"at", {0.008, 0.5, 0.5}}, {"normal", {1, 0, 0}}},
                          json{{"cmd", "sheet"}, {"at", {0.5, 0.5, 0.5}}, {"dir", {1, 0, 0}}}, json{{"cmd", "check"}}}) {
    const Status s = session.execute(cmd, dir);
    ASSERT_TRUE(s.ok()) << cmd.dump() << ": " << s.error().message;
  }
  const json warnings = session.report().at("validity").at("warnings");
  ASSERT_EQ(warnings.size(), 4u) << warnings.dump();
  for (const json& w : warnings) {
    EXPECT_NE(w.at("message").get<std::string>().find("sheet 1 passes"), std::string::npos) << w.dump();
    EXPECT_NEAR(w.at("at")[0].get<double>(), 0.0, 1e-12);  // at the corner
  }
}

}  // namespace
