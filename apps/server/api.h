#pragma once
// The HTTP API of `dualblock serve` over one Session, as a plain request -> response function so
// that tests drive it without sockets. Endpoints: docs in apps/server/README.md.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dualblock/session/session.h"

namespace dualblock::server {

struct ApiRequest {
  std::string method;  // "GET" or "POST"
  std::string path;    // "/api/..."
  std::string body;
  std::string content_type;
  std::map<std::string, std::string> query;
};

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

struct ApiOptions {
  std::filesystem::path work_dir;           // load and export paths must lie inside; default: cwd
  std::size_t max_body_bytes = 1 << 20;     // larger request bodies get 413
  std::chrono::milliseconds lock_wait{2000};  // a request waits this long for a short one before 409
  SessionOptions session;                   // its callbacks are wrapped to report progress
};

class Api {
 public:
  explicit Api(ApiOptions options = {});
  ~Api();

  // Never throws: every failure is a 4xx/5xx response with {"error": message}.
  ApiResponse handle(const ApiRequest& request);

  // The model or journal given on the command line, run through the same paths as the UI's commands.
  Status open(const std::filesystem::path& model_or_journal);

  const std::filesystem::path& work_dir() const { return work_dir_; }

 private:
  struct Progress {
    std::string command, step;
    double fraction = -1;
    std::chrono::steady_clock::time_point started;
  };
  struct Preview {
    nlohmann::json command;
    std::shared_ptr<const DualSheet> sheet;
  };
  struct Caches;

  struct Route;
  struct RouteCall;
  enum class Access;
  static const std::vector<Route>& routes();
  ApiResponse route(const ApiRequest& request);
  ApiResponse accept(const nlohmann::json& body);
  ApiResponse boundary_view();
  ApiResponse singularities_view();
  ApiResponse frames_view(const nlohmann::json& body);
  ApiResponse sheet_view(const std::string& id_text);
  ApiResponse zones_view();
  ApiResponse section_view(const nlohmann::json& body);
  ApiResponse blocks_view();
  ApiResponse hex_view();
  // Runs a state-changing command under the session lock (409 when another one runs).
  ApiResponse run_command(nlohmann::json command);
  Status execute_locked(const nlohmann::json& command);
  ApiResponse state_json();
  nlohmann::json state_locked();
  ApiResponse progress_json();
  std::string progress_json_command() const;
  ApiResponse journal_text(bool absolute);
  ApiResponse pick(const nlohmann::json& body);
  ApiResponse preview(const nlohmann::json& body);
  ApiResponse sheet_surface(std::uint64_t id);
  ApiResponse load_demo(const nlohmann::json& body);
  ApiResponse busy_response();
  // A path of a command confined to the working folder, relative to it; errors name the path.
  Expected<std::string> confine(const std::string& path) const;

  ApiOptions options_;
  std::filesystem::path work_dir_;
  std::unique_ptr<Session> session_;
  std::timed_mutex session_mutex_;
  std::atomic<bool> running_{false};
  std::atomic<bool> cancel_requested_{false};  // POST /api/cancel: the next progress step throws
  struct CommandCancelled : std::exception {
    const char* what() const noexcept override { return "cancelled"; }
  };
  mutable std::mutex progress_mutex_;
  Progress progress_;
  std::vector<std::string> messages_;  // recent warnings (under progress_mutex_)
  std::unique_ptr<Caches> caches_;     // display buffers per stage (under session_mutex_)
  std::optional<Preview> preview_;     // under session_mutex_
};

}  // namespace dualblock::server
