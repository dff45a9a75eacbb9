#include "dualblock/io/gmsh_generate_child.h"

#include <gmsh.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string_view>

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

namespace dualblock {

namespace {

using Clock = std::chrono::steady_clock;

// Buffered writes of plain values to a pipe (the child's side).
class PipeWriter {
 public:
  explicit PipeWriter(int fd) : fd_(fd) {}
  ~PipeWriter() { flush(); }
  template <class T>
  void put(const T& value) {
    put_bytes(&value, sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& values) {
    put<std::uint64_t>(values.size());
    put_bytes(values.data(), values.size() * sizeof(T));
  }
  void put_string(const std::string& text) {
    put<std::uint64_t>(text.size());
    put_bytes(text.data(), text.size());
  }
  bool flush() {
    std::size_t done = 0;
    while (ok_ && done < buffer_.size()) {
      const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) ok_ = false;
      else done += static_cast<std::size_t>(n);
    }
    buffer_.clear();
    return ok_;
  }

 private:
  void put_bytes(const void* data, std::size_t size) {
    buffer_.append(static_cast<const char*>(data), size);
    if (buffer_.size() >= (1u << 20)) flush();
  }
  int fd_;
  bool ok_ = true;
  std::string buffer_;
};

// Reads back what PipeWriter wrote (the parent's side); a short buffer sets failed().
class BufferReader {
 public:
  explicit BufferReader(std::string_view data) : data_(data) {}
  template <class T>
  T get() {
    T value{};
    get_bytes(&value, sizeof(T));
    return value;
  }
  template <class T>
  std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    if (failed_ || n > (data_.size() - at_) / sizeof(T)) {
      failed_ = true;
      return {};
    }
    std::vector<T> values(n);
    get_bytes(values.data(), n * sizeof(T));
    return values;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    if (failed_ || n > data_.size() - at_) {
      failed_ = true;
      return {};
    }
    std::string text(data_.substr(at_, n));
    at_ += n;
    return text;
  }
  bool failed() const { return failed_; }

 private:
  void get_bytes(void* out, std::size_t size) {
    if (failed_ || size > data_.size() - at_) {
      failed_ = true;
      return;
    }
    std::memcpy(out, data_.data() + at_, size);
    at_ += size;
  }
  std::string_view data_;
  std::size_t at_ = 0;
  bool failed_ = false;
};

// The child: meshes, then writes its status, gmsh's messages and, per entity, the nodes and
// elements. Leaves without the parent's exit handlers.
[[noreturn]] void run_child(int text_fd, int data_fd) {
  // A parent killed outright takes its meshing with it.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  ::dup2(text_fd, STDOUT_FILENO);
  if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) ::dup2(null, STDERR_FILENO);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::uint8_t status = 0;
  std::string what;
  try {
    gmsh::option::setNumber("General.Terminal", 1);
    gmsh::model::mesh::generate(3);
  } catch (const std::exception& e) {
    status = 1, what = e.what();
  } catch (...) {
    status = 1, what = "unknown exception";
  }
  std::fflush(stdout);
  PipeWriter out(data_fd);
  out.put(status);
  out.put_string(what);
  std::vector<std::string> log;
  try {
    gmsh::logger::get(log);
  } catch (...) {
  }
  out.put<std::uint64_t>(log.size());
  for (const std::string& line : log) out.put_string(line);
  if (status == 0) {
    gmsh::vectorpair entities;
    gmsh::model::getEntities(entities);
    out.put<std::uint64_t>(entities.size());
    for (const auto& [dim, tag] : entities) {
      std::vector<std::size_t> node_tags, element_node_tags;
      std::vector<double> coords, params;
      gmsh::model::mesh::getNodes(node_tags, coords, params, dim, tag, false, true);
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> element_tags, nodes_of_type;
      gmsh::model::mesh::getElements(types, element_tags, nodes_of_type, dim, tag);
      out.put<std::int32_t>(dim);
      out.put<std::int32_t>(tag);
      out.put_vector(node_tags);
      out.put_vector(coords);
      out.put_vector(params);
      out.put<std::uint64_t>(types.size());
      for (std::size_t t = 0; t < types.size(); ++t) {
        out.put<std::int32_t>(types[t]);
        out.put_vector(element_tags[t]);
        out.put_vector(nodes_of_type[t]);
      }
    }
  }
  const bool written = out.flush();
  ::close(data_fd);
  ::_exit(written ? 0 : 3);
}

struct EntityMesh {
  int dim = 0, tag = 0;
  std::vector<std::size_t> node_tags;
  std::vector<double> coords, params;
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> element_tags, element_nodes;
};

// Adds the child's mesh to the current model: every entity's nodes first, then the elements.
Status add_child_mesh(BufferReader& in) {
  const auto count = in.get<std::uint64_t>();
  if (in.failed() || count > 10'000'000) return internal_error("the meshing child's data is cut short");
  std::vector<EntityMesh> entities(count);
  for (EntityMesh& e : entities) {
    e.dim = in.get<std::int32_t>();
    e.tag = in.get<std::int32_t>();
    e.node_tags = in.get_vector<std::size_t>();
    e.coords = in.get_vector<double>();
    e.params = in.get_vector<double>();
    const auto types = in.get<std::uint64_t>();
    if (in.failed() || types > 64) return internal_error("the meshing child's data is cut short");
    for (std::uint64_t t = 0; t < types; ++t) {
      e.types.push_back(in.get<std::int32_t>());
      e.element_tags.push_back(in.get_vector<std::size_t>());
      e.element_nodes.push_back(in.get_vector<std::size_t>());
    }
    if (in.failed()) return internal_error("the meshing child's data is cut short");
  }
  for (EntityMesh& e : entities) {
    if (e.node_tags.empty()) continue;
    // Parametric coordinates go with every node of the entity or with none.
    if (e.params.size() != e.node_tags.size() * static_cast<std::size_t>(e.dim)) e.params.clear();
    gmsh::model::mesh::addNodes(e.dim, e.tag, e.node_tags, e.coords, e.params);
  }
  for (const EntityMesh& e : entities)
    if (!e.types.empty()) gmsh::model::mesh::addElements(e.dim, e.tag, e.types, e.element_tags, e.element_nodes);
  return Ok{};
}

bool contains(const std::string& line, std::string_view what) { return line.find(what) != std::string::npos; }

// The percentage of a "[ 40%] Meshing surface 12 (...)" line, or -1.
double bracket_percent(const std::string& line) {
  const std::size_t open = line.find('[');
  const std::size_t percent = line.find("%]");
  if (open == std::string::npos || percent == std::string::npos || percent < open) return -1;
  try {
    return std::stod(line.substr(open + 1, percent - open - 1));
  } catch (...) {
    return -1;
  }
}

// The first unsigned number after `what` in the line, or 0.
std::size_t number_after(const std::string& line, std::string_view what) {
  const std::size_t at = line.find(what);
  if (at == std::string::npos) return 0;
  std::size_t i = at + what.size(), value = 0;
  while (i < line.size() && line[i] == ' ') ++i;
  for (; i < line.size() && line[i] >= '0' && line[i] <= '9'; ++i) value = value * 10 + static_cast<std::size_t>(line[i] - '0');
  return value;
}

void kill_and_reap(pid_t child) {
  ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
}

}  // namespace

double generate_progress_from_line(const std::string& line, double fraction, double expected_tets,
                                   std::size_t& surface_nodes) {
  double f = -1;
  if (contains(line, "Meshing 1D")) f = 0.0;
  else if (contains(line, "Meshing curve") && bracket_percent(line) >= 0) f = 0.02 * bracket_percent(line) / 100;
  else if (contains(line, "Meshing 2D")) f = 0.02;
  else if (contains(line, "Meshing surface") && bracket_percent(line) >= 0) f = 0.02 + 0.28 * bracket_percent(line) / 100;
  else if (contains(line, "Meshing 3D")) f = 0.30;
  else if (contains(line, "Tetrahedrizing")) {
    surface_nodes = number_after(line, "Tetrahedrizing");
    f = 0.32;
  } else if (contains(line, "Reconstructing mesh")) f = 0.38;
  else if (contains(line, "nodes created")) {
    // A Delaunay mesh has about 5.1 tets per node; the refinement inserts the interior ones.
    const double created = static_cast<double>(number_after(line, "It."));
    const double interior = std::max(1.0, expected_tets / 5.1 - static_cast<double>(surface_nodes));
    f = 0.45 + 0.40 * std::min(1.0, created / interior);
  } else if (contains(line, "3D refinement terminated")) f = 0.85;
  else if (contains(line, "Optimizing mesh")) f = 0.87;
  else if (contains(line, "Done optimizing") || contains(line, "Optimization done")) f = 0.99;
  if (f < 0) return -1;
  return std::max(fraction, f);
}

Expected<GenerateInChildResult> generate_mesh_in_child(const GenerateInChildOptions& options, const Callbacks& callbacks) {
  int text[2], data[2];
  if (::pipe2(text, O_CLOEXEC) != 0) return internal_error(fmt::format("cannot mesh: no pipe ({})", std::strerror(errno)));
  if (::pipe2(data, O_CLOEXEC) != 0) {
    ::close(text[0]), ::close(text[1]);
    return internal_error(fmt::format("cannot mesh: no pipe ({})", std::strerror(errno)));
  }
  std::fflush(stdout);
  const pid_t child = ::fork();
  if (child < 0) {
    for (int fd : {text[0], text[1], data[0], data[1]}) ::close(fd);
    return internal_error(fmt::format("cannot mesh: no child process ({})", std::strerror(errno)));
  }
  if (child == 0) {
    ::close(text[0]), ::close(data[0]);
    run_child(text[1], data[1]);
  }
  ::close(text[1]), ::close(data[1]);

  std::string received, pending_line;
  double fraction = 0;
  std::size_t surface_nodes = 0;
  auto last_report = Clock::now() - std::chrono::seconds(1);
  bool text_open = true, data_open = true;
  char chunk[1 << 16];
  try {
    callbacks.report_progress(options.step, 0.0);
    while (text_open || data_open) {
      pollfd fds[2] = {{text_open ? text[0] : -1, POLLIN, 0}, {data_open ? data[0] : -1, POLLIN, 0}};
      const int ready = ::poll(fds, 2, 50);
      if (ready < 0 && errno != EINTR) break;
      if (ready > 0 && text_open && (fds[0].revents & (POLLIN | POLLHUP | POLLERR))) {
        const ssize_t n = ::read(text[0], chunk, sizeof chunk);
        if (n <= 0) text_open = n < 0 && errno == EINTR;
        else {
          pending_line.append(chunk, static_cast<std::size_t>(n));
          for (std::size_t nl; (nl = pending_line.find('\n')) != std::string::npos; pending_line.erase(0, nl + 1)) {
            const double f = generate_progress_from_line(pending_line.substr(0, nl), fraction, options.expected_tets, surface_nodes);
            if (f >= 0) fraction = f;
          }
        }
      }
      if (ready > 0 && data_open && (fds[1].revents & (POLLIN | POLLHUP | POLLERR))) {
        const ssize_t n = ::read(data[0], chunk, sizeof chunk);
        if (n <= 0) data_open = n < 0 && errno == EINTR;
        else received.append(chunk, static_cast<std::size_t>(n));
      }
      // Every 50 ms at most: a cancel throws from here.
      if (Clock::now() - last_report >= std::chrono::milliseconds(50)) {
        last_report = Clock::now();
        callbacks.report_progress(options.step, fraction);
      }
    }
  } catch (...) {
    kill_and_reap(child);
    ::close(text[0]), ::close(data[0]);
    throw;
  }
  ::close(text[0]), ::close(data[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status))
    return input_error(fmt::format("gmsh crashed while meshing (signal {}: {})", WTERMSIG(status), ::strsignal(WTERMSIG(status))));
  BufferReader in(received);
  const auto child_status = in.get<std::uint8_t>();
  const std::string what = in.get_string();
  GenerateInChildResult result;
  const auto lines = in.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < lines && !in.failed(); ++i) result.messages.push_back(in.get_string());
  if (in.failed() || !WIFEXITED(status)) return internal_error("the meshing child ended without its result");
  if (child_status != 0) {
    for (const std::string& m : result.messages)
      if (m.rfind("Error", 0) == 0) return input_error(fmt::format("gmsh meshing failed: {}", m));
    return input_error(fmt::format("gmsh meshing failed: {}", what));
  }
  if (auto added = add_child_mesh(in); !added) return added.error();
  callbacks.report_progress(options.step, 1.0);
  return result;
}

}  // namespace dualblock
