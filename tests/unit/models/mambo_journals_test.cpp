// The MAMBO journal of issue 9 (tests/e2e/mambo/S7.jsonl), run at the paper's tet count through a
// Session as `dualblock run` does (about 10 s on 2 cores). No MAMBO journal blocks yet (docs/mambo.md):
// this test pins what S7 reaches — a valid dual structure — and the block extraction's outcome: either
// conforming blocks and a hex mesh without inverted cells, or the documented failure at a dual node.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "dualblock/session/session.h"

using namespace dualblock;
using nlohmann::json;

namespace {

const std::filesystem::path kMamboJournals = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / "e2e" / "mambo";

TEST(MamboJournals, S7GivesAValidDualStructureAndBlocksOrTheKnownDualNodeFailure) {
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

  // Both holes' boundary sheets close (the lug's only with the frame's tau 16); the tube's outer column
  // (sheet 10) and the horizontal sheet between the O-grids (11) stop on singular lines.
  const json& sheets = r.at("sheets");
  ASSERT_EQ(sheets.size(), 14u);
  for (const json& s : sheets) {
    const int id = s.at("id");
    if (id == 10 || id == 11) {
      EXPECT_EQ(s.at("status"), "stopped") << "sheet " << id;
      bool on_line = false;
      for (const json& stop : s.at("stops")) on_line |= stop.at("reason") == "singular_line";
      EXPECT_TRUE(on_line) << "sheet " << id;
    } else {
      EXPECT_EQ(s.at("status"), "closed") << "sheet " << id;
    }
  }
  EXPECT_EQ(sheets[0].at("kind"), "boundary");
  EXPECT_EQ(sheets[1].at("kind"), "boundary");

  EXPECT_EQ(r.at("validity").at("valid"), true);
  EXPECT_TRUE(r.at("validity").at("violations").empty());
  EXPECT_GT(r.at("validity").at("dual_nodes").get<int>(), 0);

  const Status blocks = session.execute(json{{"cmd", "blocks"}}, kMamboJournals);
  if (blocks.ok()) {
    const json b = session.report().at("blocks");
    EXPECT_EQ(b.at("conforming"), true);
    EXPECT_GT(b.at("count").get<int>(), 0);
    const Status hex = session.execute(json{{"cmd", "hex"}, {"cells", 2}}, kMamboJournals);
    ASSERT_TRUE(hex.ok()) << hex.error().message;
    EXPECT_EQ(session.report().at("hex").at("inverted"), 0);
  } else {
    // The documented blocker: a dual node where the tube hole's boundary sheet runs within an edge of
    // the hole and the three sheets do not cross cleanly.
    EXPECT_NE(blocks.error().message.find("do not cross cleanly"), std::string::npos) << blocks.error().message;
  }
}

}  // namespace
