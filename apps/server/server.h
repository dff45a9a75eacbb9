#pragma once
// `dualblock serve`: the browser UI and the API of api.h over HTTP (cpp-httplib), one Session.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "api.h"

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace dualblock::server {

struct ServerOptions {
  std::string host = "127.0.0.1";  // loopback unless asked otherwise
  int port = 8080;                 // 0: any free port
  std::filesystem::path work_dir;  // default: the current folder
  std::filesystem::path web_dir;   // the built UI; default: found next to the build (see find_web_dir)
  std::optional<std::filesystem::path> open;  // a model or journal to run first
  std::size_t max_body_bytes = 1 << 20;
  int threads = 8;            // kept ready; more start while all are taken, up to max_threads
  int max_threads = 128;      // connections served at once: slow clients cannot take them all
  int read_timeout_s = 5;     // one read of a request (a client that sends nothing is dropped)
  int keep_alive_timeout_s = 5;
  SessionOptions session;
};

// The folder holding the built UI (index.html): $DUALBLOCK_WEB_DIR, the build tree's web/, the
// source tree's web/dist; empty when none has index.html.
std::filesystem::path find_web_dir();

// An HTTP server in a background thread (tests, and run_server below).
class HttpServer {
 public:
  explicit HttpServer(ServerOptions options);
  ~HttpServer();
  // Binds and starts serving; returns the port (the chosen one when options.port is 0).
  Expected<int> start();
  void stop();
  Api& api();
  std::string url() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  void serve_api(const httplib::Request& req, httplib::Response& res);
};

// Opens options.open (if any), prints the URL on stdout, serves until the process is stopped.
// Returns a process exit code (0, 3 when the model or journal fails, 4 when the port is taken).
int run_server(const ServerOptions& options);

}  // namespace dualblock::server
