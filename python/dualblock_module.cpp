// dualblock._core: the Session of src/dualblock/session for Python (pybind11). The typed methods
// live in dualblock/__init__.py; they build journal commands (docs/journal.md) and run them here,
// so Python, the CLI and the server drive one code path. Meshes come out as read-only numpy views
// of the session's own arrays, kept alive by the stage that holds them.
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "dualblock/session/journal.h"
#include "dualblock/session/report_html.h"
#include "dualblock/session/session.h"

namespace py = pybind11;
using namespace dualblock;

namespace {

// Raised for every failed command; .kind is "input", "usage" or "internal".
PyObject* g_error = nullptr;

[[noreturn]] void raise(const Error& error) {
  const char* kind = error.kind == ErrorKind::input ? "input" : error.kind == ErrorKind::usage ? "usage" : "internal";
  py::object exc = py::reinterpret_borrow<py::object>(g_error)(error.message);
  exc.attr("kind") = kind;
  PyErr_SetObject(g_error, exc.ptr());
  throw py::error_already_set();
}

// A read-only array over `data` that keeps `owner` (a shared stage) alive.
template <class T, class Owner>
py::array view(const T* data, std::vector<py::ssize_t> shape, std::shared_ptr<const Owner> owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(T);
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = stride;
    stride *= shape[k];
  }
  auto* keep = new std::shared_ptr<const Owner>(std::move(owner));
  py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<const Owner>*>(p); });
  static const T empty{};
  py::array a(py::dtype::of<T>(), shape, strides, data ? data : &empty, base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

class PySession {
 public:
  PySession() {
    SessionOptions options;
    auto messages = messages_;
    options.callbacks.log = [messages](LogLevel level, const std::string& text) {
      if (level != LogLevel::warning) return;
      const std::lock_guard<std::mutex> lock(messages->mutex);
      messages->warnings.push_back(text);
    };
    session_ = std::make_unique<Session>(std::move(options));
  }

  // Runs one command given as JSON text; relative paths resolve against base_dir.
  void execute(const std::string& command_json, const std::string& base_dir) {
    nlohmann::json command;
    if (Status depth = check_json_depth(command_json); !depth) raise(depth.error());
    try {
      command = nlohmann::json::parse(command_json);
    } catch (const nlohmann::json::exception& e) {
      raise(input_error(std::string("the command is not JSON: ") + e.what()));
    }
    Status ok = Ok{};
    {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(busy_);
      ok = session_->execute(command, base_dir);
    }
    if (!ok) raise(ok.error());
  }

  void run_journal(const std::string& path) {
    JournalRunResult result;
    {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(busy_);
      result = dualblock::run_journal(*session_, path);
    }
    if (!result.status) raise(result.status.error());
  }

  std::vector<std::string> take_warnings() {
    const std::lock_guard<std::mutex> lock(messages_->mutex);
    return std::exchange(messages_->warnings, {});
  }

  // Readers take the lock too: another Python thread may be running a command (the GIL is released).
  std::string report_json() const {
    const std::lock_guard<std::mutex> lock(busy_);
    return session_->report().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  std::string journal_json() const {
    const std::lock_guard<std::mutex> lock(busy_);
    return nlohmann::json(session_->journal()).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  std::string report_html(const std::string& title) const {
    const std::lock_guard<std::mutex> lock(busy_);
    return format_report_html(session_->report(), title, &session_->state());
  }
  bool can_undo() const {
    const std::lock_guard<std::mutex> lock(busy_);
    return session_->can_undo();
  }
  bool can_redo() const {
    const std::lock_guard<std::mutex> lock(busy_);
    return session_->can_redo();
  }

  std::shared_ptr<const Model> model() const {
    const std::lock_guard<std::mutex> lock(busy_);
    if (!session_->state().model) raise(input_error("no model is loaded (run 'load' first)"));
    return session_->state().model;
  }
  std::shared_ptr<const HexStage> hex() const {
    const std::lock_guard<std::mutex> lock(busy_);
    if (!session_->state().hex) raise(input_error("no hex mesh (run 'hex' first)"));
    return session_->state().hex;
  }
  // A copy of the sheet's entry (its DualSheet is shared and immutable).
  SessionSheet sheet(std::uint64_t id) const {
    const std::lock_guard<std::mutex> lock(busy_);
    for (const SessionSheet& s : session_->sheets())
      if (s.id == id) return s;
    raise(input_error("there is no sheet " + std::to_string(id)));
  }
  std::vector<std::uint32_t> sheet_ids() const {
    const std::lock_guard<std::mutex> lock(busy_);
    std::vector<std::uint32_t> ids;
    for (const SessionSheet& s : session_->sheets()) ids.push_back(s.id);
    return ids;
  }

 private:
  struct Messages {
    std::mutex mutex;
    std::vector<std::string> warnings;
  };
  std::shared_ptr<Messages> messages_ = std::make_shared<Messages>();
  mutable std::mutex busy_;  // one command or reader at a time
  std::unique_ptr<Session> session_;
};

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "dualblock's session (use the dualblock package, not this module)";
  m.attr("__version__") = DUALBLOCK_VERSION;
  static py::exception<std::runtime_error> error(m, "Error", PyExc_RuntimeError);
  g_error = error.ptr();

  py::class_<PySession>(m, "Session")
      .def(py::init<>())
      .def("execute", &PySession::execute, py::arg("command_json"), py::arg("base_dir"))
      .def("run_journal", &PySession::run_journal, py::arg("path"))
      .def("take_warnings", &PySession::take_warnings)
      .def("report_json", &PySession::report_json)
      .def("journal_json", &PySession::journal_json)
      .def("report_html", &PySession::report_html, py::arg("title"))
      .def("can_undo", &PySession::can_undo)
      .def("can_redo", &PySession::can_redo)
      .def("sheet_ids", &PySession::sheet_ids)
      .def("tet_vertices",
           [](const PySession& s) {
             auto model = s.model();
             const auto& p = model->mesh.points();
             return view(p.empty() ? nullptr : p[0].data(), {py::ssize_t(p.size()), 3}, model);
           })
      .def("tets",
           [](const PySession& s) {
             // TetMesh keeps its connectivity private: a copy, #T by 4.
             auto model = s.model();
             const TetMesh& mesh = model->mesh;
             py::array_t<std::uint32_t> out({py::ssize_t(mesh.num_tets()), py::ssize_t(4)});
             auto a = out.mutable_unchecked<2>();
             for (std::size_t t = 0; t < mesh.num_tets(); ++t)
               for (int k = 0; k < 4; ++k) a(t, k) = mesh.tet_vertex(TetId(static_cast<std::uint32_t>(t)), k).value;
             return out;
           })
      .def("hex_points",
           [](const PySession& s) {
             auto hex = s.hex();
             const auto& p = hex->mesh.points;
             return view(p.empty() ? nullptr : p[0].data(), {py::ssize_t(p.size()), 3}, hex);
           })
      .def("hex_cells",
           [](const PySession& s) {
             auto hex = s.hex();
             const auto& c = hex->mesh.hexes;
             return view(c.empty() ? nullptr : c[0].data(), {py::ssize_t(c.size()), 8}, hex);
           })
      .def("hex_blocks",
           [](const PySession& s) {
             auto hex = s.hex();
             const auto& b = hex->mesh.hex_block;
             return view(b.data(), {py::ssize_t(b.size())}, hex);
           })
      .def("scaled_jacobian",
           [](const PySession& s) {
             auto hex = s.hex();
             const auto& q = hex->quality.scaled_jacobian;
             return view(q.data(), {py::ssize_t(q.size())}, hex);
           })
      .def("sheet_surface", [](const PySession& s, std::uint64_t id) {
        const SessionSheet sheet = s.sheet(id);
        const auto& p = sheet.sheet->surface_points;
        const auto& t = sheet.sheet->surface_triangles;
        return py::make_tuple(view(p.empty() ? nullptr : p[0].data(), {py::ssize_t(p.size()), 3}, sheet.sheet),
                              view(t.empty() ? nullptr : t[0].data(), {py::ssize_t(t.size()), 3}, sheet.sheet));
      });
}
