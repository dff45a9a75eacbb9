#pragma once
// gmsh is a process-wide library: one initialisation, a current model, a message log.
// GmshSession owns that state for the process: it initialises gmsh once, silences its
// terminal output, captures its messages, and serialises every use behind one mutex.
// Each loaded CAD model keeps a shared_ptr to it so projections stay valid.
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace dualblock {

class GmshSession {
 public:
  // The process's session, created on first use and finalised when the last user lets go.
  static std::shared_ptr<GmshSession> acquire();
  ~GmshSession();
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

  std::mutex& mutex() { return mutex_; }
  // Messages gmsh logged since the last call (clears the log).
  std::vector<std::string> take_messages();
  // A unique model name for a new model.
  std::string new_model_name();

 private:
  GmshSession();
  std::mutex mutex_;
  int next_model_ = 0;
};

// The text of an exception thrown by gmsh (it throws std::string in 4.8) or of any other one.
std::string describe_current_exception();

}  // namespace dualblock
