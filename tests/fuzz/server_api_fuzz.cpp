// libFuzzer target: the server's request handler (Api::handle) on sequences of requests to one
// session holding the demo part at 3,000 tets (scripts/fuzz). An input is up to 8 requests
// separated by a blank line, each "METHOD PATH[?QUERY]\nBODY". The commands that mesh or
// write (load, load_demo, frame, hex, export, command) are left out: they take seconds, and the
// journal target fuzzes their validation. After each input its accepted commands are undone, so
// that inputs depend on each other as little as the undo history allows. Every 4,096 inputs the
// session starts afresh: its journal and history only grow, and each request got slower with them
// (200 executions/s at the start, 56 after 68,000).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include <unistd.h>

#include "api.h"

namespace {

using dualblock::server::Api;
using dualblock::server::ApiRequest;

Api* g_api = nullptr;
std::filesystem::path g_dir;
std::uint64_t g_inputs = 0;
constexpr std::uint64_t kInputsPerSession = 4096;

// A session holding the demo part at 3,000 tets and its frame field, in a folder of its own.
void start_session() {
  delete g_api;
  const std::filesystem::path dir = g_dir / std::to_string(g_inputs);
  std::error_code ec;
  std::filesystem::remove_all(g_dir, ec);
  std::filesystem::create_directories(dir);
  dualblock::server::ApiOptions options;
  options.work_dir = dir;
  g_api = new Api(options);
  ApiRequest load{"POST", "/api/load_demo", R"({"tets": 3000})", "application/json", {}};
  if (g_api->handle(load).status != 200) std::abort();
  ApiRequest frame{"POST", "/api/frame", "{}", "application/json", {}};
  if (g_api->handle(frame).status != 200) std::abort();
}

bool expensive(std::string_view path) {
  for (std::string_view p : {"/api/load", "/api/load_demo", "/api/frame", "/api/hex", "/api/export", "/api/command"})
    if (path == p) return true;
  return false;
}

// +1 for an accepted command that undo takes back, -1 for an undo.
int state_step(const ApiRequest& r) {
  if (r.method != "POST") return 0;
  if (r.path == "/api/undo") return -1;
  for (std::string_view p : {"/api/accept", "/api/remove", "/api/redo", "/api/check", "/api/blocks"})
    if (r.path == p) return 1;
  return 0;
}

ApiRequest parse(std::string_view chunk) {
  ApiRequest r;
  const std::size_t nl = chunk.find('\n');
  const std::string_view line = chunk.substr(0, nl);
  r.body = nl == std::string_view::npos ? std::string() : std::string(chunk.substr(nl + 1));
  const std::size_t sp = line.find(' ');
  r.method = std::string(line.substr(0, sp));
  std::string_view target = sp == std::string_view::npos ? std::string_view() : line.substr(sp + 1);
  const std::size_t q = target.find('?');
  r.path = std::string(target.substr(0, q));
  if (q != std::string_view::npos) {
    const std::string_view query = target.substr(q + 1);
    const std::size_t eq = query.find('=');
    r.query[std::string(query.substr(0, eq))] = eq == std::string_view::npos ? "" : std::string(query.substr(eq + 1));
  }
  r.content_type = "application/json";
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = std::filesystem::temp_directory_path() / ("dualblock-fuzz-api-" + std::to_string(::getpid()));
  std::atexit([] {
    std::error_code ec;
    std::filesystem::remove_all(g_dir, ec);
  });
  start_session();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (++g_inputs % kInputsPerSession == 0) start_session();
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  int accepted = 0;
  std::size_t start = 0;
  for (int n = 0; n < 8 && start <= input.size(); ++n) {
    const std::size_t end = input.find("\n\n", start);
    const ApiRequest request = parse(input.substr(start, end == std::string_view::npos ? end : end - start));
    if (!expensive(request.path)) {
      const auto response = g_api->handle(request);
      if (response.status < 100 || response.status > 599) std::abort();
      if (response.status == 200) accepted += state_step(request);
    }
    if (end == std::string_view::npos) break;
    start = end + 2;
  }
  for (int i = 0; i < accepted; ++i) g_api->handle({"POST", "/api/undo", "{}", "application/json", {}});
  for (int i = 0; i < -accepted; ++i) g_api->handle({"POST", "/api/redo", "{}", "application/json", {}});
  return 0;
}
