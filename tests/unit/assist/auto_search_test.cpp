// `auto`: blocking with no picks, on the cube and two HexMe parts at small tet counts. Every verdict is
// the session's own (report keys), and the journal `dualblock auto --out` writes replays to the same blocks.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "dualblock/session/session.h"
#include "support/temp_dir.h"

using namespace dualblock;
using nlohmann::json;

namespace {

void expect_blocked(const json& r) {
  ASSERT_TRUE(r.contains("auto")) << r.dump();
  EXPECT_EQ(r["auto"]["status"], "blocked") << r["auto"].dump(1);
  EXPECT_TRUE(r["validity"]["valid"].get<bool>());
  EXPECT_TRUE(r["blocks"]["conforming"].get<bool>());
  EXPECT_TRUE(r["hex"]["covering"].get<bool>());
  EXPECT_EQ(r["hex"]["inverted"], 0);
  EXPECT_GE(r["auto"]["accepted"].get<int>(), 3);
  EXPECT_GE(r["auto"]["tried"].get<int>(), r["auto"]["accepted"].get<int>());
}

TEST(Auto, BlocksTheCubeWithItsThreeMidSheets) {
  Session s;
  for (const json& c : {json{{"cmd", "load"}, {"path", DUALBLOCK_TEST_DATA_DIR "/models/cube.geo"}, {"tets", 8000}},
                        json{{"cmd", "frame"}}, json{{"cmd", "auto"}, {"time_limit", 60}}})
    ASSERT_TRUE(s.execute(c, ".").ok()) << c.dump();
  const json r = s.report();
  expect_blocked(r);
  EXPECT_EQ(r["blocks"]["count"], 1);
  EXPECT_EQ(r["auto"]["sheets"], 3);
  EXPECT_EQ(s.sheets().size(), 3u);
  for (const auto& sheet : s.sheets()) EXPECT_EQ(sheet.sheet->status, SheetStatus::closed);
  // One step of undo takes the whole search back.
  ASSERT_TRUE(s.execute({{"cmd", "undo"}}, ".").ok());
  EXPECT_TRUE(s.sheets().empty());
  EXPECT_FALSE(s.report().contains("auto"));
}

struct CliRun {
  int code = -1;
  std::string out;
};
CliRun cli(const std::string& args) {
  CliRun r;
  FILE* pipe = ::popen((std::string(DUALBLOCK_CLI) + " -q " + args + " 2>/dev/null").c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

void auto_and_replay(const std::string& model, int tets) {
  dualblock::testing::TempDir dir;
  const CliRun a = cli("auto " + model + " --tets " + std::to_string(tets) + " --time-limit 60 --json --out " + dir.path().string());
  ASSERT_EQ(a.code, 0) << a.out;
  const json first = json::parse(a.out);
  expect_blocked(first);
  ASSERT_TRUE(std::filesystem::exists(dir.path() / "auto.jsonl"));
  ASSERT_TRUE(std::filesystem::exists(dir.path() / "report.json"));
  const CliRun replay = cli("run " + (dir.path() / "auto.jsonl").string() + " --json");
  ASSERT_EQ(replay.code, 0) << replay.out;
  const json second = json::parse(replay.out);
  EXPECT_EQ(second["blocks"]["count"], first["blocks"]["count"]);
  EXPECT_EQ(second["sheets"].size(), first["sheets"].size());
  EXPECT_EQ(second["hex"]["cells"], first["hex"]["cells"]);
  EXPECT_EQ(second["hex"]["inverted"], 0);
  EXPECT_TRUE(second["validity"]["valid"].get<bool>());
}

TEST(Auto, BlocksTheHexMeCubeAndItsJournalReplays) {
  auto_and_replay(DUALBLOCK_SHARED_DIR "/models/hexme/s01o_cube.geo", 8000);
}

TEST(Auto, BlocksTheHexMeCylinderAndItsJournalReplays) {
  // The O-grid, the mid-sheet between the caps, and two sheets through the axis between its lines.
  auto_and_replay(DUALBLOCK_SHARED_DIR "/models/hexme/s15o_cylinder.stp", 10000);
}

TEST(Auto, RefusesATimeLimitOverAnHour) {
  Session s;
  ASSERT_TRUE(s.execute({{"cmd", "load"}, {"path", DUALBLOCK_TEST_DATA_DIR "/models/cube.geo"}, {"tets", 2000}}, ".").ok());
  ASSERT_TRUE(s.execute({{"cmd", "frame"}}, ".").ok());
  const Status r = s.execute({{"cmd", "auto"}, {"time_limit", 4000}}, ".");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "'auto': 'time_limit' 4000 is over the limit of 3600 seconds");
  EXPECT_TRUE(s.sheets().empty());
}

}  // namespace

namespace {

// A search cut off before it can trace, check and mesh three sheets (1 ms) ends partial: the report
// says so and the exit code is 1.
TEST(Auto, PartialExitsOne) {
  dualblock::testing::TempDir dir;
  const CliRun a = cli(std::string("auto ") + DUALBLOCK_TEST_DATA_DIR "/models/cube.geo --tets 2000 --time-limit 0.001 --json");
  ASSERT_EQ(a.code, 1) << a.out;
  EXPECT_EQ(json::parse(a.out)["auto"]["status"], "partial");
}

}  // namespace
