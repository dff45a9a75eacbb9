// The assist endpoints: POST /api/suggest and /api/auto answer like /api/command, and each suggestion's
// command posts to /api/command as it stands.
#include <gtest/gtest.h>

#include <filesystem>

#include "api.h"
#include "support/temp_dir.h"

namespace dualblock::server {
namespace {

using json = nlohmann::json;

ApiResponse post(Api& api, const std::string& path, const json& body = json::object()) {
  return api.handle({"POST", path, body.dump(), "application/json", {}});
}

TEST(AssistApi, SuggestionsPostAsCommandsAndAutoBlocks) {
  dualblock::testing::TempDir dir;
  std::filesystem::copy_file(DUALBLOCK_TEST_DATA_DIR "/models/cube.geo", dir.path() / "cube.geo");
  Api api({dir.path()});
  ASSERT_EQ(post(api, "/api/load", {{"path", "cube.geo"}, {"tets", 4000}}).status, 200);
  ASSERT_EQ(post(api, "/api/frame").status, 200);
  const ApiResponse r = post(api, "/api/suggest");
  ASSERT_EQ(r.status, 200) << r.body;
  const json answer = json::parse(r.body);
  EXPECT_EQ(answer["command"], (json{{"cmd", "suggest"}}));
  const json list = answer["state"]["report"]["suggestions"]["list"];
  ASSERT_GE(list.size(), 3u);
  EXPECT_EQ(answer["state"]["can_undo"], true);  // load and frame; suggest is no step
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(list[i]["source"], "feature");
    const ApiResponse c = post(api, "/api/command", list[i]["command"]);
    ASSERT_EQ(c.status, 200) << c.body;
  }
  const json checked = json::parse(post(api, "/api/check").body);
  EXPECT_TRUE(checked["state"]["report"]["validity"]["valid"].get<bool>());
  // Auto from there: already valid, blocks and meshes it.
  const ApiResponse a = post(api, "/api/auto", {{"time_limit", 30}});
  ASSERT_EQ(a.status, 200) << a.body;
  const json report = json::parse(a.body)["state"]["report"];
  EXPECT_EQ(report["auto"]["status"], "blocked");
  EXPECT_EQ(report["blocks"]["count"], 1);
  EXPECT_EQ(report["hex"]["inverted"], 0);
  EXPECT_EQ(post(api, "/api/auto", {{"time_limit", "soon"}}).status, 400);
}

}  // namespace
}  // namespace dualblock::server
