// The server's API, driven through Api::handle (no sockets) and, for what only HTTP shows
// (compression, oversized bodies, static files), through HttpServer on a free port.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <thread>

#include "api.h"
#include "buffers.h"
#include "dualblock/session/demo_model.h"
#include "server.h"
#include "support/temp_dir.h"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace dualblock::server {
namespace {

using json = nlohmann::json;
using dualblock::testing::TempDir;

ApiResponse get(Api& api, const std::string& path, std::map<std::string, std::string> query = {}) {
  return api.handle({"GET", path, "", "", std::move(query)});
}
ApiResponse post(Api& api, const std::string& path, const json& body = json::object()) {
  return api.handle({"POST", path, body.dump(), "application/json", {}});
}
json body_of(const ApiResponse& r) { return json::parse(r.body); }
std::string error_of(const ApiResponse& r) {
  const json b = json::parse(r.body, nullptr, false);
  return b.is_object() && b.contains("error") ? b["error"].get<std::string>() : "";
}

std::filesystem::path e2e(const std::string& name) {
  return std::filesystem::path(DUALBLOCK_TEST_DATA_DIR).parent_path() / "e2e" / name;
}

// ---------- without a model ----------

TEST(ServerApi, EmptySessionState) {
  TempDir dir;
  Api api({dir.path()});
  const auto r = get(api, "/api/state");
  ASSERT_EQ(r.status, 200);
  const json s = body_of(r);
  EXPECT_FALSE(s["model"]);
  EXPECT_FALSE(s["can_undo"]);
  EXPECT_EQ(s["journal_length"], 0);
  EXPECT_EQ(body_of(get(api, "/api/progress"))["busy"], false);
  EXPECT_EQ(get(api, "/api/journal").status, 200);
}

TEST(ServerApi, BadRequestsAreFourHundredsWithAMessage) {
  TempDir dir;
  Api api({dir.path()});
  EXPECT_EQ(get(api, "/api/nothing").status, 404);
  EXPECT_EQ(api.handle({"PUT", "/api/state", "", "", {}}).status, 405);
  EXPECT_EQ(get(api, "/api/pick").status, 405);  // a POST endpoint
  // Not JSON, or JSON of the wrong shape.
  EXPECT_EQ(api.handle({"POST", "/api/command", "{\"cmd\":", "application/json", {}}).status, 400);
  EXPECT_EQ(api.handle({"POST", "/api/command", "[1,2]", "application/json", {}}).status, 400);
  EXPECT_EQ(api.handle({"POST", "/api/command", "{}", "text/plain", {}}).status, 415);
  auto r = post(api, "/api/command", {{"cmd", "fly"}});
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(error_of(r).find("fly"), std::string::npos) << r.body;
  r = post(api, "/api/command", {{"cmd", 3}});
  EXPECT_EQ(r.status, 400);
  // A command's unknown field is the session's error, with its name.
  r = post(api, "/api/check", {{"relax", true}});
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(error_of(r).find("relax"), std::string::npos) << r.body;
  // Nothing to show yet.
  EXPECT_EQ(get(api, "/api/boundary").status, 409);
  EXPECT_EQ(get(api, "/api/zones").status, 409);
  EXPECT_EQ(get(api, "/api/blocks").status, 409);
  EXPECT_EQ(get(api, "/api/hex").status, 409);
  EXPECT_EQ(post(api, "/api/pick", {{"at", {0, 0, 0}}}).status, 409);
  EXPECT_EQ(post(api, "/api/accept").status, 409);
  EXPECT_EQ(post(api, "/api/undo").status, 400);  // nothing to undo
  EXPECT_EQ(body_of(get(api, "/api/state"))["journal_length"], 0);
}

TEST(ServerApi, OversizedBodiesAre413) {
  TempDir dir;
  ApiOptions options{dir.path()};
  options.max_body_bytes = 1000;
  Api api(options);
  const auto r = api.handle({"POST", "/api/command", std::string(2000, ' '), "application/json", {}});
  EXPECT_EQ(r.status, 413);
  EXPECT_NE(error_of(r).find("limit"), std::string::npos);
}

TEST(ServerApi, PathsOutsideTheWorkingFolderAre403) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "work");
  dir.write("outside.geo", dualblock::kDemoModelGeo);
  Api api({dir.path() / "work"});
  for (const char* path : {"../outside.geo", "/etc/passwd", "sub/../../outside.geo"}) {
    const auto r = post(api, "/api/load", {{"path", path}});
    EXPECT_EQ(r.status, 403) << path;
    EXPECT_NE(error_of(r).find("outside the working folder"), std::string::npos) << r.body;
  }
  // A symbolic link inside that leads outside is outside too.
  std::filesystem::create_symlink(dir.path() / "outside.geo", dir.path() / "work" / "link.geo");
  EXPECT_EQ(post(api, "/api/load", {{"path", "link.geo"}}).status, 403);
  EXPECT_EQ(post(api, "/api/export", {{"path", "../out.vtu"}}).status, 403);
  EXPECT_EQ(post(api, "/api/export", {{"path", ""}}).status, 403);
  EXPECT_EQ(body_of(get(api, "/api/state"))["journal_length"], 0);
}

// A second frame keeps the sheets (traced again on the new field, same ids); the UI fetches their
// new surfaces by id.
TEST(ServerApi, ANewFieldKeepsTheSheets) {
  TempDir dir;
  Api api({dir.path()});
  ASSERT_EQ(post(api, "/api/load_demo", {{"tets", 3000}}).status, 200);
  ASSERT_EQ(post(api, "/api/frame").status, 200);
  ASSERT_EQ(post(api, "/api/command", {{"cmd", "sheet"}, {"at", {2.0, 0.27, 0.52}}, {"dir", {1, 0, 0}}}).status, 200);
  const auto before = get(api, "/api/sheets/1");
  ASSERT_EQ(before.status, 200);
  const auto r = post(api, "/api/frame", {{"tau", 4}});
  ASSERT_EQ(r.status, 200) << r.body;
  const json report = body_of(r)["state"]["report"];
  ASSERT_EQ(report["sheets"].size(), 1u);
  EXPECT_EQ(report["sheets"][0]["id"], 1);
  ASSERT_EQ(report["frame"]["retraced"].size(), 1u);
  EXPECT_EQ(report["frame"]["retraced"][0]["id"], 1);
  EXPECT_EQ(get(api, "/api/sheets/1").status, 200);
  EXPECT_EQ(body_of(get(api, "/api/sheets")).size(), 1u);
}

// ---------- the demo part, loaded once ----------

class DemoApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    api_ = new Api({dir_->path()});
    const auto r = post(*api_, "/api/load_demo", {{"tets", 3000}});
    ASSERT_EQ(r.status, 200) << r.body;
    const auto f = post(*api_, "/api/frame");
    ASSERT_EQ(f.status, 200) << f.body;
  }
  static void TearDownTestSuite() {
    delete api_;
    delete dir_;
  }
  Api& api() { return *api_; }
  json state() { return body_of(get(api(), "/api/state")); }
  static TempDir* dir_;
  static Api* api_;
};
TempDir* DemoApi::dir_ = nullptr;
Api* DemoApi::api_ = nullptr;

TEST_F(DemoApi, BoundaryBufferIsTheMeshBoundary) {
  const json s = state();
  const auto r = get(api(), "/api/boundary");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "application/octet-stream");
  const ParsedBuffer b = parse_buffer(r.body);
  ASSERT_TRUE(b.ok);
  const std::size_t faces = s["report"]["mesh"]["boundary_faces"];
  EXPECT_EQ(b.count("triangles"), 3 * faces);
  EXPECT_EQ(b.count("surface"), faces);
  const std::size_t vertices = b.count("positions") / 3;
  for (std::uint32_t v : b.u32("triangles")) ASSERT_LT(v, vertices);
  const std::size_t surfaces = s["report"]["geometry"]["surfaces"];
  for (std::uint32_t id : b.u32("surface")) ASSERT_LT(id, surfaces);
  for (std::uint32_t t : b.u32("face_tet")) ASSERT_LT(t, s["report"]["mesh"]["tets"].get<std::size_t>());
  // The demo part is the box [0,4]x[0,2]x[0,1].
  for (float x : b.f32("positions")) ASSERT_TRUE(x >= -1e-4f && x <= 4 + 1e-4f);
  EXPECT_GT(b.count("segments"), 0u);
  // One position per CAD vertex: the box's 8 corners are among them, on the box.
  const std::size_t geom_vertices = s["report"]["geometry"]["vertices"];
  ASSERT_EQ(b.count("geom_vertices"), 3 * geom_vertices);
  EXPECT_GE(geom_vertices, 8u);
  for (float x : b.f32("geom_vertices")) ASSERT_TRUE(x >= -1e-4f && x <= 4 + 1e-4f);
  // A curve id per sharp segment, every one a curve of the part.
  ASSERT_EQ(b.count("segment_curve"), b.count("segments") / 2);
  for (std::uint32_t c : b.u32("segment_curve")) ASSERT_LT(c, s["report"]["geometry"]["curves"].get<std::size_t>());
}

TEST_F(DemoApi, SingularLinesAsPolylines) {
  const json s = state();
  const auto r = get(api(), "/api/singularities");
  ASSERT_EQ(r.status, 200);
  const ParsedBuffer b = parse_buffer(r.body);
  const std::size_t lines = s["report"]["singularity"]["lines"];
  EXPECT_EQ(b.count("line_offsets"), lines + 1);
  EXPECT_EQ(b.count("valence"), lines);
  const auto offsets = b.u32("line_offsets");
  EXPECT_EQ(offsets.back(), b.count("positions") / 3);
  for (std::size_t l = 0; l < lines; ++l) EXPECT_GE(offsets[l + 1] - offsets[l], 2u);
}

TEST_F(DemoApi, PickGivesTheTetAndItsOrthonormalAxes) {
  auto r = post(api(), "/api/pick", {{"at", {0.5, 0.5, 0.5}}});
  ASSERT_EQ(r.status, 200) << r.body;
  json p = body_of(r);
  EXPECT_TRUE(p["inside"]);
  EXPECT_EQ(p["at"], json({0.5, 0.5, 0.5}));
  // The point lies in the tet: in the bounding box of its vertices.
  for (int k = 0; k < 3; ++k) {
    double lo = 1e9, hi = -1e9;
    for (const auto& v : p["tet_vertices"]) lo = std::min(lo, v[k].get<double>()), hi = std::max(hi, v[k].get<double>());
    EXPECT_LE(lo, 0.5 + 1e-12);
    EXPECT_GE(hi, 0.5 - 1e-12);
  }
  ASSERT_EQ(p["axes"].size(), 3u);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += p["axes"][i][k].get<double>() * p["axes"][j][k].get<double>();
      EXPECT_NEAR(d, i == j ? 1 : 0, 1e-9);
    }
  // A point on the top face: stepped inside.
  r = post(api(), "/api/pick", {{"at", {0.5, 0.5, 1.0}}});
  p = body_of(r);
  EXPECT_LE(p["at"][2].get<double>(), 1.0);
  // Just outside the part (within 5% of its diagonal): the nearest tet, and a point inside it.
  r = post(api(), "/api/pick", {{"at", {0.5, 0.5, 1.1}}});
  ASSERT_EQ(r.status, 200);
  p = body_of(r);
  EXPECT_FALSE(p["inside"]);
  EXPECT_LT(p["at"][2].get<double>(), 1.0 + 1e-9);
  // Bad points, and points far from the part.
  EXPECT_EQ(post(api(), "/api/pick", {{"at", {0.5, 0.5, 1.5}}}).status, 400);
  EXPECT_EQ(post(api(), "/api/pick", {{"at", {0.5, 0.5}}}).status, 400);
  EXPECT_EQ(post(api(), "/api/pick", {{"at", {0.5, "x", 0.5}}}).status, 400);
  EXPECT_EQ(post(api(), "/api/pick", json::object()).status, 400);
}

TEST_F(DemoApi, FramesNearAPoint) {
  auto r = post(api(), "/api/frames", {{"at", {1, 1, 0.5}}, {"radius", 0.5}, {"max", 50}});
  ASSERT_EQ(r.status, 200) << r.body;
  const ParsedBuffer b = parse_buffer(r.body);
  const std::size_t n = b.count("positions") / 3;
  EXPECT_GT(n, 0u);
  EXPECT_LE(n, 50u);
  EXPECT_EQ(b.count("axes"), 9 * n);
  const auto p = b.f32("positions");
  for (std::size_t i = 0; i < n; ++i)
    EXPECT_LE(std::hypot(p[3 * i] - 1.0, p[3 * i + 1] - 1.0, p[3 * i + 2] - 0.5), 0.5 + 1e-6);
  EXPECT_EQ(post(api(), "/api/frames", {{"at", {1, 1, 0.5}}, {"radius", -1}}).status, 400);
  EXPECT_EQ(post(api(), "/api/frames", {{"at", {1, 1, 0.5}}, {"radius", 1}, {"max", 0}}).status, 400);
}

// A quick preview answers a stopping field sheet at its first stop (partial, its verdict stopped);
// the whole preview and accepting both give the whole sheet; a sheet that meets no stop is whole at once.
TEST_F(DemoApi, QuickPreviewIsPartialOnlyForAStoppingSheet) {
  const json bbox = state()["report"]["bbox"];
  bool partial_seen = false, whole_seen = false;
  for (int i = 1; i < 40 && !(partial_seen && whole_seen); ++i) {
    json at = json::array();
    for (int k = 0; k < 3; ++k) {
      const double lo = bbox[k], hi = bbox[k + 3];
      at.push_back(lo + (0.1 + 0.8 * std::fmod(i * (0.618034 + 0.13 * k), 1.0)) * (hi - lo));
    }
    const auto p = post(api(), "/api/pick", {{"at", at}});
    if (p.status != 200 || !body_of(p)["inside"] || body_of(p)["singular"]) continue;
    for (int k = 0; k < 3; ++k) {
      const json command = {{"cmd", "sheet"}, {"at", at}, {"dir", body_of(p)["axes"][k]}};
      json quick_body = command;
      quick_body["quick"] = true;
      const auto q = post(api(), "/api/preview", quick_body);
      ASSERT_EQ(q.status, 200) << q.body;
      const json quick = parse_buffer(q.body).header["meta"];
      EXPECT_EQ(quick["command"], command);  // "quick" is no field of the command
      EXPECT_EQ(body_of(get(api(), "/api/state"))["preview_command"], command);
      const auto w = post(api(), "/api/preview", command);
      ASSERT_EQ(w.status, 200) << w.body;
      const json whole = parse_buffer(w.body).header["meta"];
      EXPECT_FALSE(whole["partial"]);
      if (quick["partial"]) {
        if (partial_seen) continue;
        partial_seen = true;
        EXPECT_EQ(quick["status"], "stopped");
        EXPECT_EQ(whole["status"], "stopped");
        EXPECT_LT(quick["tets"].get<int>(), whole["tets"].get<int>());
        // Accepted after the quick answer alone, the sheet is the whole one.
        ASSERT_EQ(post(api(), "/api/preview", quick_body).status, 200);
        const auto a = post(api(), "/api/accept");
        ASSERT_EQ(a.status, 200) << a.body;
        EXPECT_EQ(body_of(a)["state"]["report"]["sheets"].back()["tets"], whole["tets"]);
        ASSERT_EQ(post(api(), "/api/undo").status, 200);
      } else if (!whole_seen) {
        whole_seen = true;
        EXPECT_EQ(quick["status"], whole["status"]);
        EXPECT_EQ(quick["tets"], whole["tets"]);
        EXPECT_EQ(quick["triangles"], whole["triangles"]);
      }
    }
  }
  EXPECT_TRUE(partial_seen);
  EXPECT_TRUE(whole_seen);
  EXPECT_EQ(post(api(), "/api/preview", {{"cmd", "sheet"}, {"at", {0.7, 0.6, 0.5}}, {"dir", {1, 0, 0}}, {"quick", 1}}).status, 400);
  EXPECT_EQ(post(api(), "/api/discard").status, 200);
}

TEST_F(DemoApi, PreviewChangesNothingAcceptUndoRedoRemove) {
  const json before = state();
  const json command = {{"cmd", "sheet"}, {"at", {0.7, 0.6, 0.5}}, {"dir", {1, 0, 0}}};
  auto r = post(api(), "/api/preview", command);
  ASSERT_EQ(r.status, 200) << r.body;
  const ParsedBuffer preview = parse_buffer(r.body);
  EXPECT_GT(preview.count("triangles"), 0u);
  EXPECT_GT(preview.header["meta"]["tets"].get<int>(), 0);
  json s = state();
  EXPECT_EQ(s["journal_length"], before["journal_length"]);
  EXPECT_EQ(s["report"]["sheets"].size(), before["report"]["sheets"].size());
  EXPECT_TRUE(s["preview"]);

  // Bad previews.
  EXPECT_EQ(post(api(), "/api/preview", {{"cmd", "check"}}).status, 400);
  EXPECT_EQ(post(api(), "/api/preview", {{"cmd", "sheet"}, {"at", {0.7, 0.6, 0.5}}}).status, 400);  // no dir
  r = post(api(), "/api/preview", {{"cmd", "sheet"}, {"at", {9, 9, 9}}, {"dir", {1, 0, 0}}});
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(error_of(r).find("outside"), std::string::npos) << r.body;
  // A boundary sheet preview with the user's offset says the offset it took; a bad choice is a 400.
  r = post(api(), "/api/preview", {{"cmd", "boundary_sheet"}, {"at", {0.7, 0.6, 1.0}}, {"offset", 0.05}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_DOUBLE_EQ(parse_buffer(r.body).header["meta"]["offset"].get<double>(), 0.05);
  r = post(api(), "/api/preview", {{"cmd", "boundary_sheet"}, {"at", {0.7, 0.6, 1.0}}, {"surfaces", {999}}});
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(error_of(r).find("surface 999 does not exist"), std::string::npos) << r.body;

  // Accept takes the last good preview.
  r = post(api(), "/api/preview", command);
  ASSERT_EQ(r.status, 200);
  r = post(api(), "/api/accept");
  ASSERT_EQ(r.status, 200) << r.body;
  s = body_of(r)["state"];
  ASSERT_EQ(s["report"]["sheets"].size(), before["report"]["sheets"].size() + 1);
  const std::uint32_t id = s["report"]["sheets"].back()["id"];
  EXPECT_FALSE(s["preview"]);
  EXPECT_EQ(post(api(), "/api/accept").status, 409);  // consumed
  // The accepted sheet is the previewed one.
  r = get(api(), "/api/sheets/" + std::to_string(id));
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(parse_buffer(r.body).count("triangles"), preview.count("triangles"));
  EXPECT_EQ(get(api(), "/api/sheets/999").status, 404);
  EXPECT_EQ(get(api(), "/api/sheets/x1").status, 400);
  EXPECT_EQ(body_of(get(api(), "/api/sheets")).size(), s["report"]["sheets"].size());

  r = post(api(), "/api/undo");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body_of(r)["state"]["report"]["sheets"].size(), before["report"]["sheets"].size());
  EXPECT_TRUE(body_of(r)["state"]["can_redo"]);
  r = post(api(), "/api/redo");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body_of(r)["state"]["report"]["sheets"].back()["id"], id);

  EXPECT_EQ(post(api(), "/api/remove", {{"id", 999}}).status, 400);
  EXPECT_EQ(post(api(), "/api/remove", {{"id", "one"}}).status, 400);
  r = post(api(), "/api/remove", {{"id", id}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body_of(r)["state"]["report"]["sheets"].size(), before["report"]["sheets"].size());
  post(api(), "/api/undo");  // the sheet is back for the tests after this one
}

TEST_F(DemoApi, CheckZonesSectionBlocksAndTheJournal) {
  if (state()["report"]["sheets"].empty())
    ASSERT_EQ(post(api(), "/api/command", {{"cmd", "sheet"}, {"at", {0.7, 0.6, 0.5}}, {"dir", {1, 0, 0}}}).status, 200);
  auto r = post(api(), "/api/check");
  ASSERT_EQ(r.status, 200) << r.body;
  const json s = body_of(r)["state"];
  const json validity = s["report"]["validity"];
  r = get(api(), "/api/zones");
  ASSERT_EQ(r.status, 200);
  ParsedBuffer b = parse_buffer(r.body);
  const std::size_t zones = validity["dual_zones"];
  EXPECT_EQ(b.header["meta"]["zones"], zones);
  EXPECT_EQ(b.count("zone"), s["report"]["mesh"]["boundary_faces"].get<std::size_t>());
  std::set<std::uint32_t> seen;
  for (std::uint32_t z : b.u32("zone")) {
    ASSERT_LT(z, zones);
    seen.insert(z);
  }
  EXPECT_GE(seen.size(), 2u);  // the sheet splits the part

  r = post(api(), "/api/section", {{"origin", {2, 1, 0.5}}, {"normal", {0, 0, 1}}});
  ASSERT_EQ(r.status, 200);
  b = parse_buffer(r.body);
  EXPECT_GT(b.count("tet"), 0u);
  const auto p = b.f32("positions");
  for (std::size_t i = 2; i < p.size(); i += 3) ASSERT_NEAR(p[i], 0.5, 1e-5);
  EXPECT_EQ(post(api(), "/api/section", {{"origin", {2, 1, 0.5}}, {"normal", {0, 0, 0}}}).status, 400);

  if (!validity["valid"]) {
    r = post(api(), "/api/blocks");
    EXPECT_EQ(r.status, 400);
    EXPECT_NE(error_of(r).find("invalid"), std::string::npos) << r.body;
  }

  // The journal replays in a new session to the same report.
  r = get(api(), "/api/journal");
  ASSERT_EQ(r.status, 200);
  const auto journal = dir_->write("session.jsonl", r.body);
  Session replay;
  const JournalRunResult result = run_journal(replay, journal);
  ASSERT_TRUE(result.status.ok()) << result.status.error().message;
  json a = replay.report(), e = body_of(get(api(), "/api/report"));
  for (json* j : {&a, &e}) {
    j->erase("timings_s");
    for (auto& sheet : (*j)["sheets"]) sheet.erase("time_ms");
    (*j)["model"].erase("path");
  }
  EXPECT_EQ(a, e);
  // Absolute paths on request: replays from any folder.
  r = get(api(), "/api/journal", {{"absolute", "1"}});
  EXPECT_NE(r.body.find(dir_->path().string()), std::string::npos);
}

TEST_F(DemoApi, OneCommandAtATime) {
  // A slow load (a finer mesh of the demo) in one thread; the others are refused with 409 meanwhile.
  ApiResponse slow;
  std::thread worker([&] { slow = post(api(), "/api/load_demo", {{"tets", 60000}}); });
  bool saw_busy = false;
  for (int i = 0; i < 4000 && !saw_busy; ++i) {
    saw_busy = body_of(get(api(), "/api/progress"))["busy"];
    if (!saw_busy) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(saw_busy);
  const auto refused = post(api(), "/api/check");
  const auto refused_read = get(api(), "/api/state");
  worker.join();
  ASSERT_EQ(slow.status, 200) << slow.body;
  EXPECT_EQ(refused.status, 409);
  EXPECT_TRUE(body_of(refused)["busy"]);
  EXPECT_NE(error_of(refused).find("load"), std::string::npos) << refused.body;
  // A read waits up to 2 s for the command (ServerRobust.ReadsWaitForAShortCommand pins both cases).
  EXPECT_TRUE(refused_read.status == 409 || refused_read.status == 200) << refused_read.status;
  // Back to the small model for the others.
  EXPECT_EQ(post(api(), "/api/undo").status, 200);
}

// ---------- blocks and hex on the cube ----------

TEST(ServerApi, CubeBlocksHexAndExport) {
  TempDir dir;
  Api api({dir.path()});
  ASSERT_TRUE(api.open(e2e("cube_3_sheets.jsonl")).ok());
  json s = body_of(get(api, "/api/state"));
  ASSERT_TRUE(s["blocks"]) << s.dump();
  auto r = get(api, "/api/blocks");
  ASSERT_EQ(r.status, 200);
  ParsedBuffer b = parse_buffer(r.body);
  EXPECT_EQ(b.header["meta"]["count"], 1);
  EXPECT_EQ(b.count("corners"), 24u);
  EXPECT_EQ(b.count("jacobian"), 1u);
  // The journal's load path was rewritten against the working folder: the journal replays from there.
  r = get(api, "/api/journal");
  EXPECT_NE(r.body.find("cube.geo"), std::string::npos);

  r = post(api, "/api/hex", {{"cells", 2}});
  ASSERT_EQ(r.status, 200) << r.body;
  r = get(api, "/api/hex");
  ASSERT_EQ(r.status, 200) << r.body;
  b = parse_buffer(r.body);
  const std::size_t hexes = b.header["meta"]["hexes"];
  EXPECT_EQ(hexes, 8u);  // one block, 2 cells per edge
  EXPECT_EQ(b.count("jacobian"), hexes);
  EXPECT_EQ(b.count("quad_hex"), 6u * 4u);
  for (float v : b.f32("jacobian")) EXPECT_GT(v, 0.0f);
  // The hexes a plane cuts, whole: z = 0.49 crosses the lower layer of the 2 x 2 x 2 cells.
  r = post(api, "/api/hex_section", {{"origin", {0, 0, 0.49}}, {"normal", {0, 0, 1}}});
  ASSERT_EQ(r.status, 200) << r.body;
  b = parse_buffer(r.body);
  EXPECT_EQ(b.header["meta"]["hexes"], 4);
  EXPECT_EQ(b.count("quads"), 4u * 6u * 4u);
  EXPECT_EQ(b.count("positions"), 3u * 18u);  // a 3 x 3 x 2 grid of nodes
  EXPECT_EQ(post(api, "/api/hex_section", {{"origin", {0, 0, 0.49}}, {"normal", {0, 0, 0}}}).status, 400);
  // Check after hex, nothing changed: the blocks and the hex mesh stay, and undo still undoes the hex.
  r = post(api, "/api/check");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_FALSE(body_of(r)["changed"]);
  s = body_of(r)["state"];
  EXPECT_TRUE(s["hex"]);
  EXPECT_EQ(s["history"]["undo"].back()["label"], "hex mesh");
  EXPECT_EQ(s["history"]["undo"][2]["label"], "sheet #1");
  EXPECT_EQ(s["history"]["undo"][2]["command"]["cmd"], "sheet");
  EXPECT_EQ(get(api, "/api/hex").status, 200);
  r = post(api, "/api/undo");
  s = body_of(r)["state"];
  EXPECT_FALSE(s["hex"]);
  EXPECT_EQ(s["history"]["redo"][0]["label"], "hex mesh");
  ASSERT_EQ(post(api, "/api/redo").status, 200);
  // A pending preview's command is in the state, so a reloaded page can show it again.
  const json command = {{"cmd", "sheet"}, {"at", {0.3, 0.3, 0.3}}, {"dir", {1, 0, 0}}};
  ASSERT_EQ(post(api, "/api/preview", command).status, 200);
  s = body_of(get(api, "/api/state"));
  EXPECT_TRUE(s["preview"]);
  EXPECT_EQ(s["preview_command"], command);
  ASSERT_EQ(post(api, "/api/discard").status, 200);
  EXPECT_FALSE(body_of(get(api, "/api/state")).contains("preview_command"));
  r = post(api, "/api/export", {{"path", "out.vtu"}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out.vtu"));
}

// ---------- over HTTP ----------

TEST(ServerHttp, ServesTheApiWithoutCompressionAndRejectsLargeBodies) {
  TempDir dir;
  dir.write("index.html", "<!doctype html><title>dualblock test page</title>" + std::string(4000, ' '));
  ServerOptions options;
  options.port = 0;
  options.work_dir = dir.path();
  options.web_dir = dir.path();
  options.max_body_bytes = 4096;
  HttpServer server(options);
  auto port = server.start();
  ASSERT_TRUE(port.ok()) << port.error().message;
  httplib::Client client("127.0.0.1", *port);
  const httplib::Headers offer = {{"Accept-Encoding", "br, gzip, deflate"}};
  auto res = client.Get("/api/state", offer);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_FALSE(res->has_header("Content-Encoding"));
  EXPECT_EQ(json::parse(res->body)["model"], false);
  res = client.Get("/index.html", offer);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_FALSE(res->has_header("Content-Encoding"));
  EXPECT_NE(res->body.find("dualblock test page"), std::string::npos);
  res = client.Post("/api/command", std::string(10000, ' '), "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  res = client.Post("/api/command", "{\"cmd\":\"nope\"}", "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(json::parse(res->body)["error"].get<std::string>().find("nope"), std::string::npos);
  server.stop();
}

TEST(ServerHttp, BindsLoopbackByDefault) {
  ServerOptions options;
  EXPECT_EQ(options.host, "127.0.0.1");
}

}  // namespace
}  // namespace dualblock::server
