// The server under attack and careless use (issue rows 1-5, 12, 14): every request ends in a
// clear 4xx or success, the process keeps serving, nothing is used out of range.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <random>
#include <thread>
#include <fmt/format.h>

#include "api.h"
#include "server.h"
#include "support/temp_dir.h"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace dualblock::server {
namespace {

using json = nlohmann::json;
using dualblock::testing::TempDir;
using Clock = std::chrono::steady_clock;

ApiResponse get(Api& api, const std::string& path) { return api.handle({"GET", path, "", "", {}}); }
ApiResponse post_text(Api& api, const std::string& path, const std::string& body) {
  return api.handle({"POST", path, body, "application/json", {}});
}
ApiResponse post(Api& api, const std::string& path, const json& body = json::object()) {
  return post_text(api, path, body.dump());
}
std::string error_of(const ApiResponse& r) {
  const json b = json::parse(r.body, nullptr, false);  // every answer is valid JSON
  EXPECT_FALSE(b.is_discarded()) << r.body;
  return b.is_object() && b.contains("error") ? b["error"].get<std::string>() : "";
}
bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr const char* kCube = "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n";

// The unit cube with a frame field and three sheets, loaded once.
class CubeApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    dir_->write("cube.geo", kCube);
    api_ = new Api({dir_->path()});
    ASSERT_EQ(post(*api_, "/api/load", {{"path", "cube.geo"}, {"tets", 1500}}).status, 200);
    ASSERT_EQ(post(*api_, "/api/frame").status, 200);
    for (const json dir : {json{1, 0, 0}, json{0, 1, 0}, json{0, 0, 1}})
      ASSERT_EQ(post(*api_, "/api/command", {{"cmd", "sheet"}, {"at", {0.47, 0.52, 0.49}}, {"dir", dir}}).status, 200);
  }
  static void TearDownTestSuite() {
    delete api_;
    delete dir_;
  }
  Api& api() { return *api_; }
  std::size_t journal_length() { return json::parse(get(api(), "/api/state").body)["journal_length"]; }
  static TempDir* dir_;
  static Api* api_;
};
TempDir* CubeApi::dir_ = nullptr;
Api* CubeApi::api_ = nullptr;

// Row 1: invalid UTF-8 in a path is echoed replaced, never thrown on.
TEST(ServerRobust, InvalidUtf8IsAnsweredAsJson) {
  TempDir dir;
  Api api({dir.path()});
  const auto r = get(api, "/api/\xff\xfe");
  EXPECT_EQ(r.status, 404);
  EXPECT_TRUE(contains(error_of(r), "no such endpoint")) << r.body;
  const auto c = post(api, "/api/command", {{"cmd", "load"}, {"path", "ok"}});
  EXPECT_EQ(c.status, 400);
  const auto bad = post_text(api, "/api/command", "{\"cmd\":\"\xff\"}");
  EXPECT_EQ(bad.status, 400);  // nlohmann refuses invalid UTF-8 in the body
  error_of(bad);
}

// Row 2: bodies nested deeper than the limit are refused before parsing.
TEST(ServerRobust, DeepJsonIsRefused) {
  TempDir dir;
  Api api({dir.path()});
  const auto r = post_text(api, "/api/command", std::string(100000, '[') + std::string(100000, ']'));
  EXPECT_EQ(r.status, 400);
  EXPECT_TRUE(contains(error_of(r), "nested deeper than 32 levels")) << r.body;
  const auto inner = post_text(api, "/api/pick", "{\"at\":" + std::string(50, '[') + std::string(50, ']') + "}");
  EXPECT_EQ(inner.status, 400);
  // Brackets inside strings do not count.
  const auto quoted = post(api, "/api/command", {{"cmd", std::string(100, '[')}});
  EXPECT_EQ(quoted.status, 400);
  EXPECT_TRUE(contains(error_of(quoted), "unknown command")) << quoted.body;
}

// Row 14: commands and reads before a load name the missing model.
TEST(ServerRobust, BeforeLoadSaysNoModel) {
  TempDir dir;
  Api api({dir.path()});
  for (const char* path : {"/api/check", "/api/blocks", "/api/hex", "/api/frame"}) {
    const auto r = post(api, path);
    EXPECT_EQ(r.status, 400) << path;
    EXPECT_TRUE(contains(error_of(r), "no model is loaded")) << path << ": " << r.body;
  }
  for (const char* path : {"/api/singularities", "/api/zones", "/api/boundary"}) {
    const auto r = get(api, path);
    EXPECT_EQ(r.status, 409) << path;
    EXPECT_TRUE(contains(error_of(r), "no model is loaded")) << path << ": " << r.body;
  }
  EXPECT_TRUE(contains(error_of(post(api, "/api/frames", {{"at", {0, 0, 0}}, {"radius", 1}})), "no model is loaded"));
}

// Row 9: a browser cannot lift the server's refusal of model scripts.
TEST(ServerRobust, TrustGeoIsTheServersDecision) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  Api api({dir.path()});
  const auto r = post(api, "/api/load", {{"path", "cube.geo"}, {"trust_geo", true}});
  EXPECT_EQ(r.status, 403);
  EXPECT_TRUE(contains(error_of(r), "--trust-geo")) << r.body;
  dir.write("evil.geo", std::string(kCube) + "System \"true\";\n");
  const auto evil = post(api, "/api/load", {{"path", "evil.geo"}, {"tets", 1000}});
  EXPECT_EQ(evil.status, 400);
  EXPECT_TRUE(contains(error_of(evil), "'System' runs a shell command")) << evil.body;
}

// Row 7: a journal append that fails refuses the command and changes nothing.
TEST(ServerRobust, FailedJournalAppendRefusesTheCommand) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  std::filesystem::create_directory(dir.path() / "journal.jsonl");  // cannot be appended to
  ApiOptions options{dir.path()};
  options.session.journal_path = dir.path() / "journal.jsonl";
  Api api(options);
  const auto r = post(api, "/api/load", {{"path", "cube.geo"}, {"tets", 1000}});
  EXPECT_EQ(r.status, 400);
  EXPECT_TRUE(contains(error_of(r), "cannot append")) << r.body;
  const json state = json::parse(get(api, "/api/state").body);
  EXPECT_FALSE(state["model"]);
  EXPECT_EQ(state["journal_length"], 0);
}

// Row 3: far and non-finite points are outside the part, never located.
TEST_F(CubeApi, FarPointsAreOutsideThePart) {
  for (const json at : {json{1e308, 1e308, 1e308}, json{-1e308, 0.5, 0.5}, json{5, 5, 5}, json{0.5, 0.5, 1e300}}) {
    const auto r = post(api(), "/api/pick", {{"at", at}});
    EXPECT_EQ(r.status, 400) << at;
    EXPECT_TRUE(contains(error_of(r), "outside the part")) << r.body;
  }
  // On the boundary (a click on a face) it is still a pick.
  EXPECT_EQ(post(api(), "/api/pick", {{"at", {1.0, 0.5, 0.5}}}).status, 200);
  EXPECT_EQ(post(api(), "/api/pick", {{"at", {1.001, 0.5, 0.5}}}).status, 200);
  for (const char* cmd : {"sheet", "plane_sheet", "boundary_sheet"}) {
    json command = {{"cmd", cmd}, {"at", {1e308, 1e308, 1e308}}};
    if (std::string(cmd) == "sheet") command["dir"] = {1, 0, 0};
    if (std::string(cmd) == "plane_sheet") command["normal"] = {1, 0, 0};
    const auto r = post(api(), "/api/preview", command);
    EXPECT_EQ(r.status, 400) << cmd;
    EXPECT_TRUE(contains(error_of(r), "outside the part")) << r.body;
  }
  EXPECT_EQ(post(api(), "/api/section", {{"origin", {0.5, 0.5, 0.5}}, {"normal", {1e308, 1e308, 1e308}}}).status, 400);
}

// Row 4: ids and counts are 64-bit and bounded; nothing is truncated to 32 bits.
TEST_F(CubeApi, IdsAndCountsAreNotTruncated) {
  const std::size_t before = journal_length();
  auto r = post(api(), "/api/remove", {{"id", 4294967297LL}});  // 2^32 + 1 is not sheet 1
  EXPECT_EQ(r.status, 400);
  EXPECT_TRUE(contains(error_of(r), "there is no sheet 4294967297")) << r.body;
  r = post(api(), "/api/remove", {{"id", 18446744073709551615ULL}});
  EXPECT_EQ(r.status, 400);
  EXPECT_TRUE(contains(error_of(r), "'remove_sheet': field 'id' is out of range, got 18446744073709551615")) << r.body;
  EXPECT_EQ(get(api(), "/api/sheets/4294967297").status, 404);
  EXPECT_EQ(get(api(), "/api/sheets/99999999999999999999").status, 400);
  r = post(api(), "/api/hex", {{"cells", 4294967297LL}});
  EXPECT_EQ(r.status, 400);
  EXPECT_TRUE(contains(error_of(r), "'hex': field 'cells' must be at most 1000")) << r.body;
  r = post(api(), "/api/hex", {{"size", 1e-300}});
  EXPECT_EQ(r.status, 400);
  EXPECT_TRUE(contains(error_of(r), "below the limit")) << r.body;
  r = post(api(), "/api/frame", {{"iterations", 4294967297LL}});
  EXPECT_EQ(r.status, 400);
  // Row 5: a huge tet count is refused at once; the server is not left busy.
  const auto start = Clock::now();
  r = post(api(), "/api/load", {{"path", "cube.geo"}, {"tets", 4294967297LL}});
  EXPECT_EQ(r.status, 400);
  EXPECT_TRUE(contains(error_of(r), "at most 5000000")) << r.body;
  EXPECT_LT(seconds_since(start), 5);
  EXPECT_EQ(json::parse(get(api(), "/api/progress").body)["busy"], false);
  EXPECT_EQ(journal_length(), before);
  EXPECT_EQ(json::parse(get(api(), "/api/sheets").body).size(), 3u);
}

// Random requests (the endpoints that stay quick on a small part, with values of every type and
// size swapped in): never a 500, never a throw, and the session still answers afterwards.
TEST_F(CubeApi, RandomRequestsAreNever500) {
  std::mt19937 rng(16);
  const std::vector<json> values = {json(nullptr), json(true), json(-1), json(0), json(4294967297LL),
                                    json(18446744073709551615ULL), json(1e308), json(-1e308), json(1e-320), json("x"),
                                    json(std::string(300, '\xff')), json::array(), json({1, 2}), json({1e308, 1e308, 1e308}),
                                    json({0.5, 0.5, 0.5}), json::object(), json({{"cmd", "undo"}}), json({0, 1, 2, 3})};
  const std::vector<std::pair<std::string, json>> templates = {
      {"/api/pick", {{"at", {0.5, 0.5, 0.5}}}},
      {"/api/preview", {{"cmd", "sheet"}, {"at", {0.4, 0.5, 0.6}}, {"dir", {1, 0, 0}}}},
      {"/api/preview", {{"cmd", "boundary_sheet"}, {"at", {0.0, 0.5, 0.5}}, {"surfaces", {0}}, {"offset", 0.1}}},
      {"/api/preview", {{"cmd", "plane_sheet"}, {"at", {0.3, 0.5, 0.5}}, {"normal", {0, 1, 0}}}},
      {"/api/frames", {{"at", {0.5, 0.5, 0.5}}, {"radius", 0.2}, {"max", 50}}},
      {"/api/section", {{"origin", {0.5, 0.5, 0.5}}, {"normal", {0, 0, 1}}}},
      {"/api/remove", {{"id", 2}}},
      {"/api/command", {{"cmd", "remove_sheet"}, {"id", 1}}},
      {"/api/accept", json::object()},
      {"/api/discard", json::object()},
      {"/api/undo", json::object()},
      {"/api/redo", json::object()},
  };
  for (int i = 0; i < 1500; ++i) {
    auto [path, body] = templates[rng() % templates.size()];
    // Swap one field (or the whole body) for another value, or add an unknown field.
    const int what = static_cast<int>(rng() % 4);
    if (what == 0) {
      body = values[rng() % values.size()];
    } else if (what == 1 && body.is_object() && !body.empty()) {
      auto it = body.begin();
      std::advance(it, static_cast<long>(rng() % body.size()));
      if (it.key() != "cmd") *it = values[rng() % values.size()];
    } else if (what == 2) {
      body["zzz"] = values[rng() % values.size()];
    }
    const auto r = post_text(api(), path, body.dump(-1, ' ', false, json::error_handler_t::replace));
    ASSERT_NE(r.status, 500) << path << " " << body.dump(-1, ' ', false, json::error_handler_t::replace) << ": " << r.body;
    ASSERT_TRUE(r.content_type != "application/json" || !json::parse(r.body, nullptr, false).is_discarded()) << r.body;
    if (i % 100 == 0) ASSERT_EQ(get(api(), "/api/sheets/" + std::to_string(rng() % 5)).status == 500, false);
  }
  // Back to the three sheets for the other tests.
  while (json::parse(get(api(), "/api/state").body)["can_undo"] &&
         json::parse(get(api(), "/api/sheets").body).size() != 3)
    ASSERT_EQ(post(api(), "/api/undo").status, 200);
  EXPECT_EQ(get(api(), "/api/state").status, 200);
}

// Fields of wrong types are 400s with the field's name, not 500s.
TEST_F(CubeApi, WrongFieldTypesAre400) {
  for (const json body : {json{{"at", {0.5, 0.5, 0.5}}, {"radius", "x"}}, json{{"at", {0.5, 0.5, 0.5}}, {"radius", 0.1}, {"max", 1e30}},
                          json{{"at", {0.5, 0.5, 0.5}}, {"radius", 0.1}, {"max", "y"}}}) {
    const auto r = post(api(), "/api/frames", body);
    EXPECT_EQ(r.status, 400) << body;
  }
  EXPECT_EQ(post(api(), "/api/frames", {{"at", {0.5, 0.5, 0.5}}, {"radius", 0.1}, {"max", 10}}).status, 200);
}

// Row 14: a read during a command waits for it (up to lock_wait), then 409.
TEST(ServerRobust, ReadsWaitForAShortCommand) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  for (const int wait_ms : {3000, 100}) {
    ApiOptions options{dir.path()};
    options.lock_wait = std::chrono::milliseconds(wait_ms);
    // The check takes 0.8 s.
    options.session.callbacks.progress = [](const std::string& step, double fraction) {
      if (step == "check" && fraction < 0) std::this_thread::sleep_for(std::chrono::milliseconds(800));
    };
    Api api(options);
    ASSERT_EQ(post(api, "/api/load", {{"path", "cube.geo"}, {"tets", 1000}}).status, 200);
    ASSERT_EQ(post(api, "/api/frame").status, 200);
    ApiResponse slow;
    std::thread worker([&] { slow = post(api, "/api/check"); });
    while (!json::parse(get(api, "/api/progress").body)["busy"]) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const auto second = post(api, "/api/check");  // a second command: refused at once
    const auto read = get(api, "/api/state");
    worker.join();
    EXPECT_EQ(slow.status, 200) << slow.body;
    EXPECT_EQ(second.status, 409);
    if (wait_ms > 1000) {
      EXPECT_EQ(read.status, 200) << read.body;
      EXPECT_TRUE(json::parse(read.body)["check"]);
    } else {
      EXPECT_EQ(read.status, 409);
    }
  }
}

// A long command can be cancelled at its next progress step; the session is as before, not busy.
TEST(ServerRobust, ALongCommandCanBeCancelled) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  ApiOptions options{dir.path()};
  options.session.callbacks.progress = [](const std::string& step, double fraction) {
    if (step == "check" && fraction < 0) std::this_thread::sleep_for(std::chrono::milliseconds(500));
  };
  Api api(options);
  ASSERT_EQ(post(api, "/api/load", {{"path", "cube.geo"}, {"tets", 1000}}).status, 200);
  ASSERT_EQ(post(api, "/api/frame").status, 200);
  EXPECT_EQ(post(api, "/api/cancel").status, 409);  // nothing runs
  ApiResponse slow;
  std::thread worker([&] { slow = post(api, "/api/check"); });
  while (!json::parse(get(api, "/api/progress").body)["busy"]) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const auto cancel = post(api, "/api/cancel");
  worker.join();
  EXPECT_EQ(cancel.status, 200) << cancel.body;
  EXPECT_EQ(slow.status, 409) << slow.body;
  EXPECT_TRUE(contains(error_of(slow), "'check' was cancelled")) << slow.body;
  const json state = json::parse(get(api, "/api/state").body);
  EXPECT_FALSE(state["check"]);
  EXPECT_EQ(state["journal_length"], 2);
  EXPECT_EQ(json::parse(get(api, "/api/progress").body)["busy"], false);
  EXPECT_EQ(post(api, "/api/check").status, 200);  // and the next one runs
}

// A .geo that never ends is parsed in a child process first: a cancel kills the child at once
// (not at the 60 s time limit) and the load fails as cancelled.
TEST(ServerRobust, ACancelStopsAGeoParse) {
  TempDir dir;
  dir.write("loop.geo", "SetFactory(\"OpenCASCADE\");\nFor i In {0:1e15}\n  x = i;\nEndFor\n");
  Api api({dir.path()});
  ApiResponse slow;
  const auto start = Clock::now();
  std::thread worker([&] { slow = post(api, "/api/load", {{"path", "loop.geo"}}); });
  while (!json::parse(get(api, "/api/progress").body)["busy"]) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the child is parsing by now
  const auto cancel = post(api, "/api/cancel");
  worker.join();
  EXPECT_EQ(cancel.status, 200) << cancel.body;
  EXPECT_LT(seconds_since(start), 30.0);
  EXPECT_EQ(slow.status, 409) << slow.body;
  EXPECT_TRUE(contains(error_of(slow), "loop.geo: stopped while gmsh was reading it (cancelled)")) << slow.body;
  EXPECT_EQ(json::parse(slow.body)["cancelled"], true) << slow.body;
  const json state = json::parse(get(api, "/api/state").body);
  EXPECT_FALSE(state["model"]);
  EXPECT_EQ(state["journal_length"], 0);
  EXPECT_EQ(json::parse(get(api, "/api/progress").body)["busy"], false);
}

// gmsh meshes in a child process: a cancel during the 3D meshing of a million tets stops it at once
// (meshing would take minutes) and the load fails as cancelled.
TEST(ServerRobust, ACancelStopsMeshing) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  std::atomic<double> meshed{0};
  ApiOptions options{dir.path()};
  options.session.callbacks.progress = [&](const std::string& step, double fraction) {
    if (step == "mesh") meshed = fraction;
  };
  Api api(options);
  ApiResponse slow;
  const auto start = Clock::now();
  std::thread worker([&] { slow = post(api, "/api/load", {{"path", "cube.geo"}, {"tets", 1000000}}); });
  while (meshed < 0.3 && seconds_since(start) < 60) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_GE(meshed.load(), 0.3);  // the child is in the 3D meshing
  const auto cancel = post(api, "/api/cancel");
  worker.join();
  EXPECT_EQ(cancel.status, 200) << cancel.body;
  EXPECT_LT(seconds_since(start), 60.0);
  EXPECT_EQ(slow.status, 409) << slow.body;
  EXPECT_TRUE(contains(error_of(slow), "cancelled")) << slow.body;
  EXPECT_EQ(json::parse(slow.body)["cancelled"], true) << slow.body;
  const json state = json::parse(get(api, "/api/state").body);
  EXPECT_FALSE(state["model"]);
  EXPECT_EQ(json::parse(get(api, "/api/progress").body)["busy"], false);
  EXPECT_EQ(post(api, "/api/load", {{"path", "cube.geo"}, {"tets", 1000}}).status, 200);  // and the next one runs
}

// A cancel after a command's last progress step comes too late: the command's answer says so.
TEST(ServerRobust, ACancelAfterTheLastStepIsTooLate) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  Api* running = nullptr;
  int cancel_status = 0;
  ApiOptions options{dir.path()};
  options.session.callbacks.progress = [&](const std::string& step, double fraction) {
    if (step == "load" && fraction >= 1 && running) cancel_status = post(*running, "/api/cancel").status;
  };
  Api api(options);
  running = &api;
  const auto load = post(api, "/api/load", {{"path", "cube.geo"}, {"tets", 1000}});
  EXPECT_EQ(cancel_status, 200);
  EXPECT_EQ(load.status, 200) << load.body;
  EXPECT_EQ(json::parse(load.body)["cancel_too_late"], true) << load.body;
  EXPECT_TRUE(json::parse(get(api, "/api/state").body)["model"]);
}

// ---------- over HTTP ----------

struct Served {
  TempDir dir;
  std::unique_ptr<HttpServer> server;
  int port = 0;
  explicit Served(ServerOptions options = {}) {
    options.port = 0;
    options.work_dir = dir.path();
    options.web_dir = dir.path();
    dir.write("index.html", "<!doctype html><title>t</title>");
    server = std::make_unique<HttpServer>(options);
    auto p = server->start();
    EXPECT_TRUE(p.ok());
    port = p.ok() ? *p : 0;
  }
};

// A second server on a taken port fails to start (httplib's default SO_REUSEPORT would let both
// listen and split the connections); a host that is no address is a usage error.
TEST(ServerRobustHttp, ATakenPortOrABadHostIsRefused) {
  Served first;
  TempDir dir;
  ServerOptions options;
  options.port = first.port;
  options.work_dir = dir.path();
  HttpServer second(options);
  const auto taken = second.start();
  ASSERT_FALSE(taken.ok());
  EXPECT_TRUE(contains(taken.error().message, fmt::format("cannot listen on 127.0.0.1:{}", first.port)))
      << taken.error().message;
  for (const char* host : {"999.1.1.1", ""}) {
    options.port = 0;
    options.host = host;
    HttpServer bad(options);
    const auto refused = bad.start();
    ASSERT_FALSE(refused.ok()) << host;
    EXPECT_EQ(refused.error().kind, ErrorKind::usage);
    EXPECT_EQ(refused.error().message, fmt::format("--host '{}' is not an address or a name this machine resolves", host));
  }
}

// Rows 1, 2, 14 over HTTP: 404 with JSON for an invalid UTF-8 path, 405 for every other method,
// 400 for a deep body, and the server keeps serving after each.
TEST(ServerRobustHttp, MalformedRequestsKeepTheServerServing) {
  Served s;
  httplib::Client client("127.0.0.1", s.port);
  auto res = client.Get("/%ff");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  EXPECT_FALSE(json::parse(res->body, nullptr, false).is_discarded()) << res->body;
  res = client.Get("/api/%ff%fe");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 404);
  EXPECT_FALSE(json::parse(res->body, nullptr, false).is_discarded()) << res->body;
  res = client.Patch("/api/state", "{}", "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  res = client.Options("/api/command");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  res = client.Put("/index.html", "x", "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  res = client.Delete("/api/state");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  res = client.Post("/api/command", std::string(100000, '[') + std::string(100000, ']'), "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  res = client.Get("/api/state");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

// What held before and must keep holding: traversal attempts, long URIs, non-JSON bodies.
TEST(ServerRobustHttp, TraversalAndOversizedRequestsStayRefused) {
  TempDir outer;
  outer.write("secret.txt", "secret");
  std::filesystem::create_directory(outer.path() / "work");
  std::filesystem::create_directory(outer.path() / "work-sibling");
  outer.write("work-sibling/x.geo", kCube);
  Api api({outer.path() / "work"});
  for (const std::string path : std::vector<std::string>{"../secret.txt", "/etc/passwd", "/proc/self/root/etc/passwd",
                                                         "../work-sibling/x.geo", std::string("a\0b", 3), "%2e%2e/secret.txt"}) {
    const auto r = post(api, "/api/load", {{"path", path}});
    EXPECT_TRUE(r.status == 403 || r.status == 400) << path << ": " << r.status;
    EXPECT_FALSE(contains(r.body, "secret\"")) << r.body;
  }
  Served s;
  s.dir.write("secret.txt", "secret");
  httplib::Client client("127.0.0.1", s.port);
  for (const char* path : {"/../secret.txt", "/%2e%2e/secret.txt", "/..%2fsecret.txt", "/index.html%00.js"}) {
    auto res = client.Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_NE(res->body, "secret") << path;
  }
  auto res = client.Get("/api/state?" + std::string(20000, 'a'));
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 414);
  res = client.Post("/api/command", "{}", "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 415);
}

// `curl -X POST URL` sends no Content-Length: httplib's own 400 says what is missing.
TEST(ServerRobustHttp, APostWithoutABodyIsToldWhatIsMissing) {
  Served s;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(s.port));
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string request = "POST /api/cancel HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  ASSERT_EQ(::send(fd, request.data(), request.size(), MSG_NOSIGNAL), static_cast<ssize_t>(request.size()));
  std::string reply;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) reply.append(buffer, static_cast<std::size_t>(n));
  ::close(fd);
  EXPECT_EQ(reply.rfind("HTTP/1.1 400", 0), 0u) << reply;
  EXPECT_TRUE(contains(reply, "a POST needs a body and its Content-Length")) << reply;
}

// Row 12: clients sending a header byte every 0.5 s take threads, but never the last one.
TEST(ServerRobustHttp, SlowClientsDoNotStarveThePool) {
  ServerOptions options;
  options.threads = 2;
  Served s(options);
  std::vector<int> sockets;
  for (int i = 0; i < 12; ++i) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(static_cast<std::uint16_t>(s.port));
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    sockets.push_back(fd);
  }
  std::atomic<bool> stop{false};
  std::thread trickle([&] {
    const std::string request = "GET /api/state HTTP/1.1\r\nHost: x\r\n";
    for (std::size_t k = 0; k < request.size() && !stop; ++k) {
      for (int fd : sockets) (void)::send(fd, &request[k], 1, MSG_NOSIGNAL);
      for (int t = 0; t < 50 && !stop; ++t) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // every slow connection holds a thread
  httplib::Client client("127.0.0.1", s.port);
  client.set_read_timeout(10, 0);
  const auto start = Clock::now();
  auto res = client.Get("/api/state");
  const double seconds = seconds_since(start);
  stop = true;
  trickle.join();
  for (int fd : sockets) ::close(fd);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_LT(seconds, 2.0);
}

}  // namespace
}  // namespace dualblock::server
