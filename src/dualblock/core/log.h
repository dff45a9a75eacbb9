#pragma once
// Progress and messages leave the library only through these callbacks.
#include <functional>
#include <string>

namespace dualblock {

enum class LogLevel { debug, info, warning };

struct Callbacks {
  // A message from a stage (warnings such as "12 unreferenced vertices").
  std::function<void(LogLevel, const std::string&)> log;
  // Progress of a long step: step name, fraction done in [0,1] (negative: unknown).
  std::function<void(const std::string& step, double fraction)> progress;

  void message(LogLevel level, const std::string& text) const {
    if (log) log(level, text);
  }
  void report_progress(const std::string& step, double fraction) const {
    if (progress) progress(step, fraction);
  }
};

}  // namespace dualblock
