#include "dualblock/io/gmsh_session.h"

#include <gmsh.h>

#include <exception>

namespace dualblock {

namespace {
std::mutex g_acquire_mutex;
std::weak_ptr<GmshSession> g_session;  // gmsh itself is global; this only mirrors it
}  // namespace

std::shared_ptr<GmshSession> GmshSession::acquire() {
  std::lock_guard lock(g_acquire_mutex);
  if (auto existing = g_session.lock()) return existing;
  std::shared_ptr<GmshSession> created(new GmshSession());
  g_session = created;
  return created;
}

GmshSession::GmshSession() {
  gmsh::initialize(0, nullptr, /*readConfigFiles=*/false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.Verbosity", 5);
  gmsh::logger::start();
}

GmshSession::~GmshSession() {
  try {
    gmsh::logger::stop();
    gmsh::finalize();
  } catch (...) {
  }
}

std::vector<std::string> GmshSession::take_messages() {
  std::vector<std::string> log;
  try {
    gmsh::logger::get(log);
    gmsh::logger::stop();
    gmsh::logger::start();
  } catch (...) {
  }
  return log;
}

std::string GmshSession::new_model_name() { return "dualblock_model_" + std::to_string(next_model_++); }

std::string describe_current_exception() {
  try {
    throw;
  } catch (const std::string& s) {
    return s;
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "unknown error";
  }
}

}  // namespace dualblock
