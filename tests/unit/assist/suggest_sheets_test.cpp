// `suggest` through the session: each source of suggestions with a planted violation or feature, at
// small tet counts (the cube and the L at 8k, the HexMe cylinder r 10, z 0..30, at 10k).
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "dualblock/assist/feature_sheets.h"
#include "dualblock/session/session.h"

using namespace dualblock;
using nlohmann::json;

namespace {

std::unique_ptr<Session> open(const std::string& path, int tets, const std::vector<json>& commands = {},
                              json frame = {{"cmd", "frame"}}) {
  auto session = std::make_unique<Session>();
  std::vector<json> all = {{{"cmd", "load"}, {"path", path}, {"tets", tets}}, frame};
  all.insert(all.end(), commands.begin(), commands.end());
  for (const json& c : all) {
    const Status s = session->execute(c, ".");
    EXPECT_TRUE(s.ok()) << c.dump() << ": " << s.error().message;
  }
  return session;
}

json suggest(Session& s) {
  const Status ok = s.execute({{"cmd", "suggest"}}, ".");
  EXPECT_TRUE(ok.ok()) << ok.error().message;
  return s.report().at("suggestions").at("list");
}

std::vector<json> from(const json& list, const std::string& source) {
  std::vector<json> out;
  for (const json& e : list)
    if (e.at("source") == source) out.push_back(e);
  return out;
}

const std::string kCube = DUALBLOCK_TEST_DATA_DIR "/models/cube.geo";
const std::string kL = DUALBLOCK_TEST_DATA_DIR "/models/l_block.geo";
const std::string kCylinder = DUALBLOCK_SHARED_DIR "/models/hexme/s15o_cylinder.stp";
const json kXSheet = {{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {1, 0, 0}}};

TEST(Suggest, CubeWithOneSheetGetsTheMissingAxesAndTheyBlockIt) {
  auto s = open(kCube, 8000, {kXSheet});
  const json list = suggest(*s);
  const auto features = from(list, "feature");
  ASSERT_EQ(features.size(), 2u) << list.dump(1);  // the x mid-sheet is there already
  const json y = features[0].at("command").at("dir") == json{0.0, 1.0, 0.0} ? features[0] : features[1];
  const json z = features[0].at("command").at("dir") == json{0.0, 0.0, 1.0} ? features[0] : features[1];
  EXPECT_EQ(y.at("command").at("cmd"), "sheet");
  EXPECT_EQ(y.at("command").at("dir"), (json{0.0, 1.0, 0.0}));
  EXPECT_DOUBLE_EQ(y.at("command").at("at")[1].get<double>(), 0.5);  // halfway between y = 0 and y = 1
  EXPECT_EQ(y.at("reason"), "mid-sheet between surface 2 and surface 3 along (0.000, 1.000, 0.000)");
  EXPECT_EQ(z.at("command").at("dir"), (json{0.0, 0.0, 1.0}));
  EXPECT_DOUBLE_EQ(z.at("command").at("at")[2].get<double>(), 0.5);
  EXPECT_EQ(z.at("reason"), "mid-sheet between surface 4 and surface 5 along (0.000, 0.000, 1.000)");
  for (const json& f : features) EXPECT_EQ(f.at("trial").at("status"), "closed");
  // Suggested, not applied: no state changed, and the two commands as given block the cube.
  EXPECT_EQ(s->sheets().size(), 1u);
  EXPECT_EQ(s->journal().back().at("cmd"), "suggest");
  ASSERT_TRUE(s->execute({{"cmd", "undo"}}, ".").ok());  // undoes the sheet, not the suggest
  EXPECT_TRUE(s->sheets().empty());
  ASSERT_TRUE(s->execute({{"cmd", "redo"}}, ".").ok());
  for (const json& c : {y.at("command"), z.at("command"), json{{"cmd", "blocks"}}}) ASSERT_TRUE(s->execute(c, ".").ok()) << c.dump();
  EXPECT_TRUE(s->check()->validity.valid);
  EXPECT_EQ(s->blocks()->blocks.blocks.size(), 1u);
}

TEST(Suggest, ZoneWithTwoCornersGetsTheSheetBetweenThem) {
  auto s = open(kCube, 8000, {kXSheet});
  const auto rule2 = from(suggest(*s), "rule 2");
  // Each half of the cube holds 4 corners: its 3 closest pairs each get the sheet between them.
  ASSERT_EQ(rule2.size(), 6u);
  for (const json& e : rule2) {
    EXPECT_EQ(e.at("rule"), 2);
    EXPECT_EQ(e.at("command").at("cmd"), "sheet");
    EXPECT_EQ(e.at("trial").at("status"), "closed");
  }
  EXPECT_EQ(rule2[0].at("reason"), "rule 2: zone 0 holds vertex 0 and vertex 1: the sheet between them");
  // Vertices 0 (0,0,0) and 1 (0,0,1): the sheet z = 0.5 between them, picked a quarter of the way from
  // their midpoint (on an edge) towards the zone's inside point.
  EXPECT_EQ(rule2[0].at("command").at("dir"), (json{0.0, 0.0, -1.0}));
  EXPECT_NEAR(rule2[0].at("command").at("at")[2].get<double>(), 0.5, 0.02);
  EXPECT_GT(rule2[0].at("command").at("at")[0].get<double>(), 0.05);  // off the edge x = y = 0
}

TEST(Suggest, CylinderWithNoSheetGetsItsOGridAndTheMidSheet) {
  auto s = open(kCylinder, 10000);
  const auto features = from(suggest(*s), "feature");
  ASSERT_EQ(features.size(), 2u);
  const json& mid = features[0].at("command").at("cmd") == "sheet" ? features[0] : features[1];
  const json& ogrid = features[0].at("command").at("cmd") == "sheet" ? features[1] : features[0];
  EXPECT_EQ(ogrid.at("command").at("cmd"), "boundary_sheet");
  EXPECT_EQ(ogrid.at("reason"), "O-grid of the boss or round on surface 0");
  EXPECT_EQ(ogrid.at("trial").at("status"), "closed");
  EXPECT_EQ(mid.at("command").at("dir"), (json{0.0, 0.0, 1.0}));
  EXPECT_DOUBLE_EQ(mid.at("command").at("at")[2].get<double>(), 15.0);  // between the caps z = 0 and z = 30
  EXPECT_EQ(mid.at("trial").at("status"), "closed");
}

TEST(Suggest, LBlockMidSheetsNameItsConcaveCurve) {
  auto s = open(kL, 8000);
  std::vector<std::uint32_t> concave;
  for (std::uint32_t c = 0; c < s->model()->geometry.curves.size(); ++c)
    if (curve_is_concave(s->model()->mesh, s->model()->geometry, CurveId(c))) concave.push_back(c);
  ASSERT_EQ(concave.size(), 1u);  // the edge at (1, 1) along z
  const std::string mirror = "beside the mirror plane of concave curve " + std::to_string(concave[0]);
  std::vector<double> x_levels, y_levels;
  for (const json& e : from(suggest(*s), "feature")) {
    if (e.at("reason").get<std::string>().find(mirror) == std::string::npos) continue;
    const json dir = e.at("command").at("dir");
    if (dir == json{1.0, 0.0, 0.0}) x_levels.push_back(e.at("command").at("at")[0].get<double>());
    if (dir == json{0.0, 1.0, 0.0}) y_levels.push_back(e.at("command").at("at")[1].get<double>());
  }
  std::sort(x_levels.begin(), x_levels.end());
  std::sort(y_levels.begin(), y_levels.end());
  // Either side of the planes x = 1 and y = 1 that continue the concave edge's faces.
  EXPECT_EQ(x_levels, (std::vector<double>{0.5, 1.5}));
  EXPECT_EQ(y_levels, (std::vector<double>{0.5, 1.5}));
}

TEST(Suggest, ZoneCrossedByTwoLinesGetsTheSheetBetweenThem) {
  // tests/e2e/cylinder_rule5.jsonl: the axial sheet leaves two lines in each half of the core.
  auto s = open(kCylinder, 10000,
                {{{"cmd", "boundary_sheet"}, {"at", {10, 0, 15}}},
                 {{"cmd", "boundary_sheet"}, {"at", {0.5, 0.5, 0}}},
                 {{"cmd", "boundary_sheet"}, {"at", {0.5, 0.5, 30}}},
                 {{"cmd", "sheet"}, {"at", {0.3, 0.2, 15.2}}, {"dir", {1, 1, 0}}}});
  const json list = suggest(*s);
  ASSERT_GE(s->report().at("suggestions").at("violations").get<int>(), 2);
  const auto rule5 = from(list, "rule 5");
  ASSERT_EQ(rule5.size(), 2u);  // one per half
  for (const json& e : rule5) {
    EXPECT_EQ(e.at("reason").get<std::string>().rfind("rule 5: zone ", 0), 0u);
    EXPECT_LT(std::abs(e.at("command").at("dir")[2].get<double>()), 0.05);  // across the lines, which run along z
  }
  // The best-ranked suggestion makes the structure valid, and does when run.
  EXPECT_EQ(list[0].at("source"), "rule 5");
  EXPECT_TRUE(list[0].at("trial").at("valid").get<bool>());
  ASSERT_TRUE(s->execute(list[0].at("command"), ".").ok());
  ASSERT_TRUE(s->execute({{"cmd", "check"}}, ".").ok());
  EXPECT_TRUE(s->check()->validity.valid);
}

TEST(Suggest, SheetsSideBySideGetTheLaterRemoved) {
  auto s = open(kCube, 8000,
                {kXSheet, {{"cmd", "sheet"}, {"at", {0.48, 0.52, 0.49}}, {"dir", {1, 0, 0}}},
                 {{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {0, 1, 0}}},
                 {{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", {0, 0, 1}}}});
  const json list = suggest(*s);
  ASSERT_FALSE(list.empty());
  EXPECT_EQ(list[0].at("command"), (json{{"cmd", "remove_sheet"}, {"id", 2}}));
  EXPECT_EQ(list[0].at("source"), "rule 7");
  EXPECT_EQ(list[0].at("trial").at("status"), "removed");
  EXPECT_EQ(list[0].at("trial").at("violations"), 0);
}

TEST(Suggest, StoppedSheetGetsRemovedOrSnapped) {
  const json stopped = {{"cmd", "sheet"}, {"at", {5.3, 5.2, 15.2}}, {"dir", {1, 1, 0}}};
  auto s = open(kCylinder, 10000, {stopped});
  ASSERT_EQ(s->sheets()[0].sheet->status, SheetStatus::stopped);
  const auto rule8 = from(suggest(*s), "rule 8");
  ASSERT_EQ(rule8.size(), 2u);
  EXPECT_EQ(rule8[0].at("command"), (json{{"cmd", "remove_sheet"}, {"id", 1}}));
  json snapped = stopped;
  snapped["snap"] = rule8[1].at("command").at("snap");
  EXPECT_EQ(rule8[1].at("command"), snapped);
  EXPECT_EQ(rule8[1].at("replaces"), 1);
  EXPECT_EQ(rule8[1].at("reason"), "rule 8: sheet 1 stops inside the part: its pick with snap (run remove_sheet 1 first)");
}

TEST(Suggest, FlatBlockGetsSheetsThroughItsMiddle) {
  // HexMe bridge (a slab on two feet, the arch's opening under it): the three mid-sheets and the arch's
  // O-grid give a valid structure whose block 1 spans the opening, flat at its corners on the ground
  // (on the field at tau 1, which these picks were made on).
  auto s = open(DUALBLOCK_SHARED_DIR "/models/hexme/s09o_bridge.step", 30000,
                {{{"at", {1.7262, 1.9103, 2.5}}, {"cmd", "sheet"}, {"dir", {0, 0, 1}}, {"snap", 2.4554}},
                 {{"at", {8.385, 2.5, 2.371}}, {"cmd", "sheet"}, {"dir", {0, 1, 0}}},
                 {{"at", {5.0, 1.457, 3.7369}}, {"cmd", "sheet"}, {"dir", {1, 0, 0}}},
                 {{"at", {3.2103, 2.5212, 1.7407}}, {"cmd", "boundary_sheet"}},
                 {{"cmd", "blocks"}}},
                {{"cmd", "frame"}, {"tau", 1}});
  ASSERT_NE(s->blocks(), nullptr);
  ASSERT_FALSE(s->blocks()->blocks.conforming);
  const json list = suggest(*s);
  const auto from_blocks = from(list, "blocks");
  ASSERT_EQ(from_blocks.size(), 3u);  // one per frame axis at the block's middle
  for (const json& e : from_blocks)
    EXPECT_EQ(e.at("reason").get<std::string>().rfind("block 1 has a flat or inverted corner (scaled Jacobian ", 0), 0u);
  EXPECT_EQ(list[0].at("source"), "blocks");
  EXPECT_TRUE(list[0].at("trial").at("valid").get<bool>());  // the horizontal one under the slab keeps it valid
}

}  // namespace
