// The MAMBO journals of issue 9 (tests/e2e/mambo), run through a Session as `dualblock run` does.
// S7 blocks (docs/mambo.md): its journal runs at the paper's tet count (about 6 s on 2 cores) and this
// test pins the facts of the result: valid, every sheet closed, conforming blocks, a hex mesh without
// inverted cells. i11o_s1 (about 8 s, with two variants of its journal that once broke the hex mesh) and
// i18o_s22 (plane sheets at its gusset foot) likewise. S40 (about 60 s at its 404k tets) does not block:
// the test pins where its blocks leave gaps. S34 does not block
// (see its header) and is not run here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "dualblock/session/session.h"

using namespace dualblock;
using nlohmann::json;

namespace {

const std::filesystem::path kMamboJournals = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / "e2e" / "mambo";

TEST(MamboJournals, S7BlocksWith36ConformingBlocksAndNoInvertedHex) {
  const auto model = std::filesystem::path(DUALBLOCK_SHARED_DIR) / "models" / "mambo" / "Simple" / "S7.step";
  if (!std::filesystem::exists(model)) GTEST_SKIP() << "no " << model;
  Session session;
  const JournalRunResult result = run_journal(session, kMamboJournals / "S7.jsonl");
  ASSERT_TRUE(result.status.ok()) << result.status.error().message;
  const json r = session.report();

  // The paper's count is a target: gmsh gives a little less.
  EXPECT_GT(r.at("mesh").at("tets").get<double>(), 0.9 * 134494);
  EXPECT_LT(r.at("mesh").at("tets").get<double>(), 1.1 * 134494);
  // Four valence-5 lines, no singular point.
  EXPECT_EQ(r.at("singularity").at("lines"), 4);
  for (const json& line : r.at("singularity").at("line_list")) EXPECT_EQ(line.at("valence"), 5);
  EXPECT_EQ(r.at("singularity").at("points_interior"), 0);
  EXPECT_EQ(r.at("singularity").at("points_boundary"), 0);

  // 15 sheets, all closed: the tube hole's boundary sheet first, then field sheets.
  const json& sheets = r.at("sheets");
  ASSERT_EQ(sheets.size(), 15u);
  for (const json& s : sheets) EXPECT_EQ(s.at("status"), "closed") << "sheet " << s.at("id");
  EXPECT_EQ(sheets[0].at("kind"), "boundary");

  EXPECT_EQ(r.at("validity").at("valid"), true);
  EXPECT_TRUE(r.at("validity").at("violations").empty());
  EXPECT_EQ(r.at("validity").at("dual_zones"), 88);
  EXPECT_EQ(r.at("validity").at("dual_nodes"), 36);

  const json& b = r.at("blocks");
  EXPECT_EQ(b.at("count"), 36);
  EXPECT_EQ(b.at("conforming"), true) << b.at("problems").dump();
  EXPECT_GT(b.at("min_corner_jacobian").get<double>(), 0);

  const json& h = r.at("hex");
  EXPECT_EQ(h.at("blocks"), 36);
  EXPECT_EQ(h.at("cells"), 36 * 27);
  EXPECT_EQ(h.at("inverted"), 0);
  EXPECT_EQ(h.at("degenerate"), 0);
  EXPECT_GT(h.at("min_scaled_jacobian").get<double>(), 0.1);
  EXPECT_LT(h.at("max_boundary_distance").get<double>(), 1e-6);
  // The hexes cover the part (the chord slivers of its curved surfaces put back).
  EXPECT_EQ(h.at("covering"), true) << h.at("problems").dump();
  EXPECT_NEAR(h.at("volume_ratio").get<double>(), 1.0, 0.01);
}

// S40 does not block (docs/mambo.md). The pocket's front valence-5 lines run across their axis (z), under the
// pad ring, from the pocket floor to the base top just outside the pad's foot; a sheet may cross a line only
// with its normal along the axis, so no sheet separates the pocket from the pad's foot there. The journal's
// structure is valid (the pad wall's layer makes the pad rim a block corner), but the zones that hold the
// pocket lines reach from the pocket to the base top or to the pad's back corners, and the blocks at them
// leave gaps: the test pins that every gap has a corner in such a zone.
TEST(MamboJournals, S40BlocksLeaveGapsAtTheZonesOfThePocketLines) {
  const auto model = std::filesystem::path(DUALBLOCK_SHARED_DIR) / "models" / "mambo" / "Simple" / "S40.step";
  ASSERT_TRUE(std::filesystem::exists(model)) << model;
  Session session;
  const JournalRunResult result = run_journal(session, kMamboJournals / "S40.jsonl");
  ASSERT_FALSE(result.status.ok());
  EXPECT_NE(result.status.error().message.find("'hex': hex mesh: the blocks are not conforming"), std::string::npos)
      << result.status.error().message;
  const json r = session.report();
  EXPECT_GT(r.at("mesh").at("tets").get<double>(), 0.9 * 414542);
  EXPECT_EQ(r.at("singularity").at("points_interior"), 0);

  // The front valence-5 lines: from the pocket floor (z -13.75) to the base top (z -8.75) in front of the
  // pocket's round end, their axis along z.
  int front_lines = 0;
  for (const json& line : r.at("singularity").at("line_list")) {
    const json& ends = line.at("ends");
    const double y0 = ends[0].at("at")[1].get<double>(), y1 = ends[1].at("at")[1].get<double>();
    if (line.at("valence") != 5 || std::max(y0, y1) > -47) continue;
    ++front_lines;
    const double z0 = ends[0].at("at")[2].get<double>(), z1 = ends[1].at("at")[2].get<double>();
    EXPECT_NEAR(std::min(z0, z1), -13.75, 1e-6);
    EXPECT_NEAR(std::max(z0, z1), -8.75, 1e-6);
    EXPECT_GT(std::abs(line.at("direction")[2].get<double>()), 0.99);
  }
  EXPECT_EQ(front_lines, 2);

  ASSERT_EQ(r.at("sheets").size(), 23u);
  for (const json& s : r.at("sheets")) EXPECT_EQ(s.at("status"), "closed") << s.at("id");
  const json& v = r.at("validity");
  EXPECT_EQ(v.at("valid"), true) << v.at("violations").dump();
  EXPECT_EQ(v.at("dual_zones"), 146);
  EXPECT_EQ(v.at("dual_nodes"), 52);

  const json& b = r.at("blocks");
  EXPECT_EQ(b.at("count"), 52);
  EXPECT_EQ(b.at("conforming"), false);
  ASSERT_EQ(b.at("problems").size(), 11u) << b.at("problems").dump();
  // A zone that holds a valence-5 line of the pocket (all four run from its floor).
  const auto holds_pocket_line = [&](std::size_t node) {
    const json& zone = v.at("zone_list").at(b.at("node_list").at(node).at("zone").get<std::size_t>());
    for (const json& line : zone.at("lines")) {
      const json& l = r.at("singularity").at("line_list").at(line.get<std::size_t>());
      if (l.at("valence") != 5) continue;
      for (const json& end : l.at("ends"))
        if (std::abs(end.at("at")[2].get<double>() + 13.75) < 1e-6) return true;
    }
    return false;
  };
  int at_pocket_lines = 0;
  for (const json& problem : b.at("problems")) {
    const std::string text = problem.get<std::string>();
    EXPECT_NE(text.find("lies on no surface"), std::string::npos) << text;
    std::size_t open = text.find("block face (");
    ASSERT_NE(open, std::string::npos) << text;
    std::string ids = text.substr(open + 12, text.find(')', open) - open - 12);
    bool found = false;
    for (std::size_t at = 0; at < ids.size();) {
      std::size_t end = ids.find(',', at);
      if (end == std::string::npos) end = ids.size();
      found = found || holds_pocket_line(std::stoul(ids.substr(at, end - at)));
      at = end + 1;
    }
    at_pocket_lines += found ? 1 : 0;
  }
  EXPECT_EQ(at_pocket_lines, 11);  // all of them
  EXPECT_FALSE(r.contains("hex"));
}

// Runs a command on the session; a failure fails the test with the command.
void expect_ok(Session& session, const json& command) {
  const Status s = session.execute(command, kMamboJournals);
  EXPECT_TRUE(s.ok()) << command.dump() << ": " << (s.ok() ? "" : s.error().message);
}

TEST(MamboJournals, I11oS1BlocksWith61ConformingBlocksAndNoInvertedHex) {
  const auto model = std::filesystem::path(DUALBLOCK_SHARED_DIR) / "models" / "hexme" / "i11o_s1.step";
  ASSERT_TRUE(std::filesystem::exists(model)) << model;
  Session session;
  const JournalRunResult result = run_journal(session, kMamboJournals / "i11o_s1.jsonl");
  ASSERT_TRUE(result.status.ok()) << result.status.error().message;
  json r = session.report();
  EXPECT_GT(r.at("mesh").at("tets").get<double>(), 0.9 * 150000);
  ASSERT_EQ(r.at("sheets").size(), 23u);
  for (const json& s : r.at("sheets")) EXPECT_EQ(s.at("status"), "closed") << s.at("id");
  // The second hub layer is the bore's boundary sheet at the offset the user chose.
  EXPECT_DOUBLE_EQ(r.at("sheets")[21].at("offset").get<double>(), 18.5);
  EXPECT_EQ(r.at("validity").at("valid"), true);
  EXPECT_EQ(r.at("validity").at("dual_zones"), 146);
  EXPECT_EQ(r.at("blocks").at("count"), 61);
  EXPECT_EQ(r.at("blocks").at("conforming"), true) << r.at("blocks").at("problems").dump();
  EXPECT_EQ(r.at("hex").at("cells"), 61 * 27);
  EXPECT_EQ(r.at("hex").at("inverted"), 0);
  EXPECT_EQ(r.at("hex").at("degenerate"), 0);
  // The per-block figures add up to the mesh's.
  ASSERT_EQ(r.at("hex").at("block_quality").size(), 61u);
  double min_sj = 1;
  for (const json& b : r.at("hex").at("block_quality")) {
    EXPECT_EQ(b.at("cells"), 27);
    EXPECT_EQ(b.at("inverted"), 0);
    min_sj = std::min(min_sj, b.at("min_scaled_jacobian").get<double>());
  }
  EXPECT_DOUBLE_EQ(min_sj, r.at("hex").at("min_scaled_jacobian").get<double>());
  EXPECT_EQ(r.at("hex").at("covering"), true) << r.at("hex").at("problems").dump();
  EXPECT_NEAR(r.at("hex").at("volume_ratio").get<double>(), 1.0, 0.01);

  // Without the z-plate's z 5.5 split (sheet 23), a block edge joins the two ends of the hub's end
  // circle across the z-plate (vertices 4, 5 at (63, 36.64, +-8)): it is the straight edge on the end
  // face, not the 335 degree arc of the circle (which gave 43 inverted hexes).
  expect_ok(session, {{"cmd", "remove_sheet"}, {"id", 23}});
  expect_ok(session, {{"cmd", "blocks"}});
  expect_ok(session, {{"cmd", "hex"}, {"cells", 3}});
  r = session.report();
  EXPECT_EQ(r.at("blocks").at("count"), 49);
  EXPECT_EQ(r.at("blocks").at("conforming"), true) << r.at("blocks").at("problems").dump();
  EXPECT_EQ(r.at("hex").at("inverted"), 0);
  EXPECT_GT(r.at("hex").at("min_scaled_jacobian").get<double>(), 0);
  for (int i = 0; i < 3; ++i) expect_ok(session, {{"cmd", "undo"}});

  // The round end's spoke at y 75 (not 72) puts a zone next to smooth curve 1, where the round end's
  // cylinder starts: its node goes on the trimmed face, not on the cylinder's far side inside the part
  // (which left a gap face at (60.9, 46.7, -2.5)).
  expect_ok(session, {{"cmd", "remove_sheet"}, {"id", 6}});
  expect_ok(session, {{"cmd", "sheet"}, {"at", {55, 75, 0}}, {"dir", {0, 1, 0}}});
  expect_ok(session, {{"cmd", "blocks"}});
  expect_ok(session, {{"cmd", "hex"}, {"cells", 3}});
  r = session.report();
  EXPECT_EQ(r.at("blocks").at("count"), 61);
  EXPECT_EQ(r.at("blocks").at("conforming"), true) << r.at("blocks").at("problems").dump();
  EXPECT_EQ(r.at("hex").at("inverted"), 0);
}


TEST(MamboJournals, I18oS22BlocksWith93ConformingBlocksAndNoInvertedHex) {
  const auto model = std::filesystem::path(DUALBLOCK_SHARED_DIR) / "models" / "hexme" / "i18o_s22.step";
  ASSERT_TRUE(std::filesystem::exists(model)) << model;
  Session session;
  const JournalRunResult result = run_journal(session, kMamboJournals / "i18o_s22.jsonl");
  ASSERT_TRUE(result.status.ok()) << result.status.error().message;
  const json r = session.report();
  EXPECT_GT(r.at("mesh").at("tets").get<double>(), 0.9 * 150000);
  EXPECT_EQ(r.at("singularity").at("points_interior"), 0);
  ASSERT_EQ(r.at("sheets").size(), 29u);
  std::size_t planes = 0;
  for (const json& s : r.at("sheets")) {
    EXPECT_EQ(s.at("status"), "closed") << s.at("id");
    planes += s.at("kind") == "plane";
  }
  EXPECT_EQ(planes, 2u);  // the gusset wall and the lever web's z 76
  EXPECT_EQ(r.at("validity").at("valid"), true);
  EXPECT_EQ(r.at("validity").at("dual_zones"), 220);
  EXPECT_EQ(r.at("blocks").at("count"), 93);
  EXPECT_EQ(r.at("blocks").at("conforming"), true) << r.at("blocks").at("problems").dump();
  EXPECT_GT(r.at("blocks").at("min_corner_jacobian").get<double>(), 0.2);
  EXPECT_EQ(r.at("hex").at("cells"), 93 * 27);
  EXPECT_EQ(r.at("hex").at("inverted"), 0);
  EXPECT_EQ(r.at("hex").at("degenerate"), 0);
  EXPECT_GT(r.at("hex").at("min_scaled_jacobian").get<double>(), 0.1);
  EXPECT_EQ(r.at("hex").at("covering"), true) << r.at("hex").at("problems").dump();
  EXPECT_NEAR(r.at("hex").at("volume_ratio").get<double>(), 1.0, 0.01);
}

}  // namespace
