#include "server.h"

#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <list>
#include <mutex>
#include <thread>

#include <fmt/format.h>
#include <httplib.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>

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

// A pool that starts another thread when every one is taken, up to a maximum: a connection held
// by a slow client (a byte every few seconds keeps httplib's per-read timeout from firing) takes a
// thread, but never the last one while fewer than `max` connections are open.
class ElasticThreadPool final : public httplib::TaskQueue {
 public:
  ElasticThreadPool(std::size_t ready, std::size_t max) : max_(std::max(ready, max)) {
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < ready; ++i) start_thread();
  }
  ~ElasticThreadPool() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    {
      std::lock_guard lock(mutex_);
      jobs_.push_back(std::move(fn));
      if (idle_ < jobs_.size() && threads_.size() < max_) start_thread();
    }
    cv_.notify_one();
  }

  void shutdown() override {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      stopping_ = true;
    }
    cv_.notify_all();
    for (auto& t : threads_)
      if (t.joinable()) t.join();
  }

 private:
  void start_thread() { threads_.emplace_back([this] { work(); }); }  // under mutex_
  void work() {
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock lock(mutex_);
        ++idle_;
        cv_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
        --idle_;
        if (jobs_.empty()) return;  // stopping, and nothing left
        fn = std::move(jobs_.front());
        jobs_.pop_front();
      }
      try {
        fn();
      } catch (...) {
        // httplib catches what handlers throw; nothing may end a worker.
      }
    }
  }

  const std::size_t max_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::list<std::thread> threads_;
  std::deque<std::function<void()>> jobs_;
  std::size_t idle_ = 0;
  bool stopping_ = false;
};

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
  const auto threads = static_cast<std::size_t>(std::max(2, impl_->options.threads));
  const auto max_threads = static_cast<std::size_t>(std::max(impl_->options.max_threads, impl_->options.threads));
  svr.new_task_queue = [threads, max_threads] { return new ElasticThreadPool(threads, max_threads); };
  svr.set_read_timeout(impl_->options.read_timeout_s, 0);
  svr.set_write_timeout(impl_->options.read_timeout_s, 0);
  svr.set_keep_alive_timeout(impl_->options.keep_alive_timeout_s);
  // httplib rejects larger bodies itself (413) before reading them; the Api checks again.
  svr.set_payload_max_length(impl_->options.max_body_bytes);
  // httplib's default adds SO_REUSEPORT: a second `serve` on a taken port would then start and
  // share the connections with the first. Reusing a closed socket's address is all we want.
  // No Nagle: httplib writes the headers and the body apart, and a body's last partial segment would
  // otherwise wait for the client's delayed ACK of the headers (40 ms on Linux): a 30-60 KiB sheet
  // preview took 45 ms more than a 700 KiB one. Accepted sockets inherit the option.
  svr.set_tcp_nodelay(true);
  svr.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    ::setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
  });
  // Debian's build brotli-compresses text at its slowest level when the browser offers it: every
  // script would take seconds on loopback. Nothing here needs compression.
  svr.set_pre_routing_handler([](const httplib::Request& req, httplib::Response&) {
    auto& headers = const_cast<httplib::Headers&>(req.headers);  // the server's own mutable request
    headers.erase("Accept-Encoding");
    return httplib::Server::HandlerResponse::Unhandled;
  });
  auto handler = [this](const httplib::Request& req, httplib::Response& res) noexcept {
    try {
      serve_api(req, res);
    } catch (...) {
      // The last resort: a 500 with a message, and the server keeps serving.
      res.status = 500;
      res.set_content(R"({"error":"unexpected failure"})", "application/json");
    }
  };
  svr.Get("/api/.*", handler);
  svr.Post("/api/.*", handler);
  // Every other method is answered 405 by the Api, not 404 by httplib.
  svr.Put("/.*", handler);
  svr.Delete("/.*", handler);
  svr.Patch("/.*", handler);
  svr.Options("/.*", handler);
  svr.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    // The path may hold invalid UTF-8 (GET /%ff): replaced, never thrown on.
    // httplib answers 400 itself to a POST or PUT without a Content-Length (curl -X POST without -d).
    const bool no_length = res.status == 400 && (req.method == "POST" || req.method == "PUT") &&
                           !req.has_header("Content-Length") && !req.has_header("Transfer-Encoding");
    const std::string message = res.status == 413   ? "request body over the size limit"
                                : res.status == 404 ? fmt::format("not found: {}", req.path)
                                : no_length         ? fmt::format("HTTP 400: a {} needs a body and its Content-Length "
                                                                  "(send {{}} when there is nothing to say)",
                                                                  req.method)
                                                    : fmt::format("HTTP {}", res.status);
    res.set_content(nlohmann::json{{"error", message}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                    "application/json");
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

void HttpServer::serve_api(const httplib::Request& req, httplib::Response& res) {
  {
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
  // A numeric address, or a name this machine resolves; checked here so the error says which.
  addrinfo hints{}, *found = nullptr;
  hints.ai_socktype = SOCK_STREAM;
  if (o.host.empty() || ::getaddrinfo(o.host.c_str(), nullptr, &hints, &found) != 0)
    return Error{ErrorKind::usage, fmt::format("--host '{}' is not an address or a name this machine resolves", o.host)};
  ::freeaddrinfo(found);
  if (port == 0) {
    port = svr.bind_to_any_port(o.host);
    if (port <= 0) return input_error(fmt::format("cannot bind {}: no free port", o.host));
  } else if (!svr.bind_to_port(o.host, port)) {
    return input_error(fmt::format("cannot listen on {}:{} (in use, or not an address of this machine)", o.host, port));
  }
  impl_->port = port;
  impl_->thread = std::thread([&svr] { svr.listen_after_bind(); });
  // Serving before returning: a stop() before the loop starts would not reach it (and join for ever).
  for (int i = 0; i < 5000 && !svr.is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return port;
}

void HttpServer::stop() {
  if (!impl_) return;
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

int run_server(const ServerOptions& options) {
  HttpServer server(options);
  // The port first: a taken one is told before a model takes minutes to load.
  auto port = server.start();
  if (!port) {
    std::cerr << "dualblock: error: " << port.error().message << "\n";
    return port.error().kind == ErrorKind::usage ? 2 : port.error().kind == ErrorKind::internal ? 4 : 3;
  }
  if (options.open) {
    std::cerr << "dualblock serve: opening " << options.open->string() << "\n";
    if (auto ok = server.api().open(*options.open); !ok) {
      std::cerr << "dualblock: error: " << ok.error().message << "\n";
      return ok.error().kind == ErrorKind::internal ? 4 : 3;
    }
  }
  if (find_web_dir().empty() && options.web_dir.empty())
    std::cerr << "warning: the browser UI is not built (run scripts/build); serving the API only\n";
  std::cout << "dualblock serve: " << server.url() << "  (working folder " << server.api().work_dir().string()
            << "; Ctrl+C stops)" << std::endl;
  // Serve until killed: the listening thread owns the loop.
  for (;;) std::this_thread::sleep_for(std::chrono::hours(24));
}

}  // namespace dualblock::server
