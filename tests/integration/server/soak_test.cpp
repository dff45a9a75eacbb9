// The server over time and under kill -9 (issue 16): 1,000 mixed requests, 8 at a time, end in
// no failure, no memory growth and a journal that replays to the same state; `serve` killed at
// random points leaves journals of complete lines that replay to the last accepted command.
// The mix undoes about as often as it adds, so the session's state (and its undo history, which
// keeps every state) stays about the same size: what grows then is a leak.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <random>
#include <set>
#include <thread>

#include "dualblock/session/journal.h"
#include "dualblock/session/session.h"
#include "server.h"
#include "support/temp_dir.h"
// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace dualblock::server {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using dualblock::testing::TempDir;

constexpr const char* kCube = "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n";

std::size_t resident_kb() {
  std::ifstream in("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE)) / 1024;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// What a report says that a replay must give again (timings left out).
json comparable(json report) {
  json out = {{"mesh", report["mesh"]}, {"geometry", report["geometry"]}};
  json sheets = json::array();
  for (auto s : report.value("sheets", json::array())) {
    s.erase("time_ms");
    sheets.push_back(s);
  }
  out["sheets"] = sheets;
  if (report.contains("validity")) out["valid"] = report["validity"]["valid"];
  return out;
}

// One request of the mix; returns its status (0: no answer).
int mixed_request(httplib::Client& client, std::mt19937& rng) {
  std::uniform_real_distribution<double> inside(0.1, 0.9), anywhere(-2, 3);
  const auto point = [&] { return json{inside(rng), inside(rng), inside(rng)}; };
  const json axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const auto post = [&](const std::string& path, const std::string& body) {
    auto res = client.Post(path, body, "application/json");
    return res ? res->status : 0;
  };
  const auto get = [&](const std::string& path) {
    auto res = client.Get(path);
    return res ? res->status : 0;
  };
  switch (rng() % 12) {
    case 0:
    case 1: return post("/api/pick", json{{"at", {anywhere(rng), anywhere(rng), anywhere(rng)}}}.dump());
    case 2:
    case 3: return post("/api/preview", json{{"cmd", "sheet"}, {"at", point()}, {"dir", axes[rng() % 3]}}.dump());
    case 4: return post("/api/accept", "{}");
    case 5:
    case 6: {
      // Undo a sheet, not the frame field; after another thread's undo took it, compute it again.
      auto state = client.Get("/api/state");
      if (!state || state->status != 200) return state ? state->status : 0;
      const json st = json::parse(state->body);
      if (!st["frames"]) return post("/api/frame", "{}");
      return st["report"].value("sheets", json::array()).empty() ? post("/api/check", "{}") : post("/api/undo", "{}");
    }
    case 7: return rng() % 2 ? post("/api/check", "{}") : get("/api/state");
    case 8: return post("/api/command", "{\"cmd\":");  // bad JSON
    case 9: return post("/api/remove", json{{"id", 4294967297LL}}.dump());
    case 10: return get("/api/%ff");
    default: return post("/api/command", std::string(64, '[') + std::string(64, ']'));
  }
}

TEST(ServerSoak, ThousandMixedRequestsEightAtATime) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  ServerOptions options;
  options.port = 0;
  options.work_dir = dir.path();
  options.session.journal_path = dir.path() / "session.jsonl";
  HttpServer server(options);
  auto port = server.start();
  ASSERT_TRUE(port.ok());
  {
    httplib::Client client("127.0.0.1", *port);
    client.set_read_timeout(60, 0);
    ASSERT_EQ(client.Post("/api/load", R"({"path":"cube.geo","tets":1500})", "application/json")->status, 200);
    ASSERT_EQ(client.Post("/api/frame", "{}", "application/json")->status, 200);
  }
  const std::set<int> allowed = {200, 400, 404, 405, 409};
  std::atomic<int> done{0}, failures{0};
  std::size_t warm_kb = 0;
  std::mutex warm_mutex;
  std::vector<std::thread> workers;
  for (int w = 0; w < 8; ++w)
    workers.emplace_back([&, w] {
      httplib::Client client("127.0.0.1", *port);
      client.set_read_timeout(60, 0);
      std::mt19937 rng(1000 + w);
      for (int i = 0; i < 125; ++i) {
        const int status = mixed_request(client, rng);
        if (!allowed.count(status)) {
          ++failures;
          ADD_FAILURE() << "status " << status;
        }
        if (++done == 300) {
          std::lock_guard lock(warm_mutex);
          warm_kb = resident_kb();
        }
      }
    });
  for (auto& t : workers) t.join();
  EXPECT_EQ(failures, 0);
  const std::size_t end_kb = resident_kb();
  EXPECT_LE(end_kb, warm_kb + warm_kb / 10) << "resident memory grew from " << warm_kb << " KB to " << end_kb << " KB";
  std::printf("soak: resident %zu KB after warm-up, %zu KB at the end\n", warm_kb, end_kb);

  httplib::Client client("127.0.0.1", *port);
  auto report = client.Get("/api/report");
  ASSERT_TRUE(report);
  const json served = json::parse(report->body);
  const std::string lines = read_all(dir.path() / "session.jsonl");
  std::printf("soak: %zu sheets at the end, %zu journal lines\n", served.value("sheets", json::array()).size(),
              static_cast<std::size_t>(std::count(lines.begin(), lines.end(), '\n')));
  server.stop();

  // The journal replays, with `dualblock run`, to the server's final report.
  const std::string command = std::string(DUALBLOCK_CLI) + " --quiet run " + (dir.path() / "session.jsonl").string() + " --json";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  ASSERT_EQ(::pclose(pipe), 0) << output;
  const json replayed = json::parse(output);
  EXPECT_EQ(comparable(replayed), comparable(served));
}

// ---------- kill -9 ----------

struct Serve {
  pid_t pid = -1;
  int port = 0;
};

// `dualblock serve MODEL --port 0 --journal J` in a child; the port read from its first line.
Serve start_serve(const fs::path& model, const fs::path& journal, const fs::path& dir) {
  int out[2];
  if (::pipe(out) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDERR_FILENO);
    ::close(out[0]);
    ::execl(DUALBLOCK_CLI, DUALBLOCK_CLI, "--quiet", "serve", model.c_str(), "--port", "0", "--dir", dir.c_str(),
            "--journal", journal.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(out[1]);
  std::string line;
  char c = 0;
  while (::read(out[0], &c, 1) == 1 && c != '\n') line += c;
  ::close(out[0]);
  const auto at = line.find("127.0.0.1:");
  Serve s{pid, at == std::string::npos ? 0 : std::atoi(line.c_str() + at + 10)};
  return s;
}

TEST(ServerKill, JournalsSurviveKillNine) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  // A small mesh: each trial's serve opens it in a fraction of a second.
  const auto model = dir.write("start.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1000}\n{\"cmd\":\"frame\"}\n");
  std::mt19937 rng(7);
  int trials_with_commands = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const fs::path journal = dir.path() / ("kill_" + std::to_string(trial) + ".jsonl");
    const Serve serve = start_serve(model, journal, dir.path());
    ASSERT_GT(serve.port, 0) << "trial " << trial;
    std::atomic<bool> stop{false};
    std::atomic<std::size_t> acknowledged{2};  // journal length of the last accepted command (load, frame)
    std::thread sender([&] {
      httplib::Client client("127.0.0.1", serve.port);
      std::mt19937 local(trial);
      std::uniform_real_distribution<double> inside(0.2, 0.8);
      const json axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      while (!stop) {
        json command;
        switch (local() % 4) {
          case 0: command = {{"cmd", "undo"}}; break;
          case 1: command = {{"cmd", "check"}}; break;
          default: command = {{"cmd", "sheet"}, {"at", {inside(local), inside(local), inside(local)}}, {"dir", axes[local() % 3]}};
        }
        auto res = client.Post("/api/command", command.dump(), "application/json");
        if (!res) break;  // killed
        if (res->status == 200) acknowledged = json::parse(res->body)["state"]["journal_length"].get<std::size_t>();
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(20 + rng() % 300));
    ::kill(serve.pid, SIGKILL);
    int status = 0;
    ::waitpid(serve.pid, &status, 0);
    stop = true;
    sender.join();

    // Complete lines only: the file is empty or ends with a newline, and every line parses.
    const std::string text = read_all(journal);
    ASSERT_TRUE(text.empty() || text.back() == '\n') << "trial " << trial;
    std::size_t torn = 0;
    auto entries = parse_journal(text, journal.string(), &torn);
    ASSERT_TRUE(entries.ok()) << entries.error().message;
    EXPECT_EQ(torn, 0u);
    // The journal holds every acknowledged command, and at most the one in flight besides.
    EXPECT_GE(entries->size(), acknowledged.load()) << "trial " << trial;
    EXPECT_LE(entries->size(), acknowledged.load() + 1) << "trial " << trial;
    if (acknowledged > 3) ++trials_with_commands;
    // It replays to the state of its last line.
    Session session;
    const JournalRunResult run = run_journal(session, journal);
    EXPECT_TRUE(run.status.ok()) << run.status.error().message;
    EXPECT_EQ(session.journal().size(), entries->size());
  }
  EXPECT_GE(trials_with_commands, 10);  // most kills came while commands were being accepted
}

}  // namespace
}  // namespace dualblock::server
