#include "server.h"

#include <cstdlib>
#include <iostream>
#include <thread>

#include <fmt/format.h>
#include <httplib.h>

namespace dualblock::server {

namespace fs = std::filesystem;

#ifndef DUALBLOCK_WEB_BUILD_DIR
#define DUALBLOCK_WEB_BUILD_DIR ""
#endif
#ifndef DUALBLOCK_WEB_SOURCE_DIST
#define DUALBLOCK_WEB_SOURCE_DIST ""
#endif

fs::path find_web_dir() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("DUALBLOCK_WEB_DIR")) candidates.emplace_back(env);
  candidates.emplace_back(DUALBLOCK_WEB_BUILD_DIR);
  candidates.emplace_back(DUALBLOCK_WEB_SOURCE_DIST);
  std::error_code ec;
  for (const auto& c : candidates)
    if (!c.empty() && fs::exists(c / "index.html", ec)) return c;
  return {};
}

namespace {
constexpr const char* kNoUiPage =
    "<!doctype html><meta charset=utf-8><title>dualblock</title><p>The browser UI is not built: run "
    "<code>scripts/setup</code> and <code>scripts/build</code> (it builds <code>web/</code> with vite). "
    "The API answers under <code>/api/</code>.";
}  // namespace

struct HttpServer::Impl {
  ServerOptions options;
  Api api;
  httplib::Server server;
  std::thread thread;
  int port = 0;
  explicit Impl(ServerOptions o)
      : options(std::move(o)), api(ApiOptions{options.work_dir, options.max_body_bytes, std::chrono::milliseconds(2000),
                                              options.session}) {}
};

HttpServer::HttpServer(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  auto& svr = impl_->server;
  const int threads = std::max(2, impl_->options.threads);
  svr.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  // httplib rejects larger bodies itself (413) before reading them; the Api checks again.
  svr.set_payload_max_length(impl_->options.max_body_bytes);
  // Debian's build brotli-compresses text at its slowest level when the browser offers it: every
  // script would take seconds on loopback. Nothing here needs compression.
  svr.set_pre_routing_handler([](const httplib::Request& req, httplib::Response&) {
    auto& headers = const_cast<httplib::Headers&>(req.headers);  // the server's own mutable request
    headers.erase("Accept-Encoding");
    return httplib::Server::HandlerResponse::Unhandled;
  });
  auto handler = [this](const httplib::Request& req, httplib::Response& res) {
    ApiRequest request;
    request.method = req.method;
    request.path = req.path;
    request.body = req.body;
    request.content_type = req.get_header_value("Content-Type");
    for (const auto& [k, v] : req.params) request.query[k] = v;
    ApiResponse response = impl_->api.handle(request);
    res.status = response.status;
    for (const auto& [k, v] : response.headers) res.set_header(k, v);
    res.set_header("Cache-Control", "no-store");
    res.set_content(std::move(response.body), response.content_type);
  };
  svr.Get("/api/.*", handler);
  svr.Post("/api/.*", handler);
  svr.Put("/api/.*", handler);
  svr.Delete("/api/.*", handler);
  svr.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string message = res.status == 413   ? "request body over the size limit"
                                : res.status == 404 ? fmt::format("not found: {}", req.path)
                                                    : fmt::format("HTTP {}", res.status);
    res.set_content(nlohmann::json{{"error", message}}.dump(), "application/json");
  });
  svr.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    res.status = 500;
    res.set_content(R"({"error":"unexpected failure"})", "application/json");
  });
  const fs::path web = impl_->options.web_dir.empty() ? find_web_dir() : impl_->options.web_dir;
  if (!web.empty() && fs::exists(web / "index.html")) {
    svr.set_mount_point("/", web.string(), {{"Cache-Control", "no-cache"}});
    svr.set_file_extension_and_mimetype_mapping("js", "text/javascript");
    svr.set_file_extension_and_mimetype_mapping("mjs", "text/javascript");
  } else {
    svr.Get("/", [](const httplib::Request&, httplib::Response& res) { res.set_content(kNoUiPage, "text/html"); });
  }
}

HttpServer::~HttpServer() { stop(); }

Api& HttpServer::api() { return impl_->api; }

std::string HttpServer::url() const {
  const std::string host = impl_->options.host == "0.0.0.0" ? "127.0.0.1" : impl_->options.host;
  return fmt::format("http://{}:{}/", host, impl_->port);
}

Expected<int> HttpServer::start() {
  auto& svr = impl_->server;
  const auto& o = impl_->options;
  int port = o.port;
  if (port == 0) {
    port = svr.bind_to_any_port(o.host);
    if (port <= 0) return input_error(fmt::format("cannot bind {}: no free port", o.host));
  } else if (!svr.bind_to_port(o.host, port)) {
    return input_error(fmt::format("cannot listen on {}:{} (in use, or not an address of this machine)", o.host, port));
  }
  impl_->port = port;
  impl_->thread = std::thread([&svr] { svr.listen_after_bind(); });
  return port;
}

void HttpServer::stop() {
  if (!impl_) return;
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

int run_server(const ServerOptions& options) {
  HttpServer server(options);
  if (options.open) {
    std::cerr << "dualblock serve: opening " << options.open->string() << "\n";
    if (auto ok = server.api().open(*options.open); !ok) {
      std::cerr << "dualblock: error: " << ok.error().message << "\n";
      return ok.error().kind == ErrorKind::internal ? 4 : 3;
    }
  }
  auto port = server.start();
  if (!port) {
    std::cerr << "dualblock: error: " << port.error().message << "\n";
    return 4;
  }
  if (find_web_dir().empty() && options.web_dir.empty())
    std::cerr << "warning: the browser UI is not built (run scripts/build); serving the API only\n";
  std::cout << "dualblock serve: " << server.url() << "  (working folder " << server.api().work_dir().string()
            << "; Ctrl+C stops)" << std::endl;
  // Serve until killed: the listening thread owns the loop.
  for (;;) std::this_thread::sleep_for(std::chrono::hours(24));
}

}  // namespace dualblock::server
