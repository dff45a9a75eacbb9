// The committed journals under tests/e2e, run through a Session as `dualblock run` does.
#include <gtest/gtest.h>

#include <algorithm>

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

}  // namespace
