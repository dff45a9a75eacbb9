#include "dualblock/io/geo_safety.h"

#include <gmsh.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstring>
#include <set>
#include <string_view>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include "dualblock/io/gmsh_session.h"
#include "dualblock/io/msh_precheck.h"
#include "dualblock/io/text_scanner.h"

namespace dualblock {

namespace fs = std::filesystem;

namespace {

struct GeoToken {
  enum Kind { word, string, symbol } kind;
  std::string text;  // a string's content without its quotes
  std::size_t line;
};

// Words, strings and one-character symbols of a .geo; comments dropped. Words keep their dots
// (General.Terminal) so that options are seen whole.
std::vector<GeoToken> tokenize(std::string_view text) {
  std::vector<GeoToken> tokens;
  std::size_t line = 1, i = 0;
  const std::size_t n = text.size();
  const auto word_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'; };
  while (i < n) {
    const char c = text[i];
    if (c == '\n') {
      ++line, ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '/' && i + 1 < n && text[i + 1] == '/') {
      while (i < n && text[i] != '\n') ++i;
    } else if (c == '/' && i + 1 < n && text[i + 1] == '*') {
      i += 2;
      while (i < n && !(text[i] == '*' && i + 1 < n && text[i + 1] == '/')) line += text[i++] == '\n';
      i += 2;
    } else if (c == '"') {
      const std::size_t start_line = line;
      std::string s;
      ++i;
      while (i < n && text[i] != '"') {
        if (text[i] == '\\' && i + 1 < n) ++i;
        line += text[i] == '\n';
        s.push_back(text[i++]);
      }
      ++i;
      tokens.push_back({GeoToken::string, std::move(s), start_line});
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t start = i;
      while (i < n && word_char(text[i])) ++i;
      tokens.push_back({GeoToken::word, std::string(text.substr(start, i - start)), line});
    } else {
      tokens.push_back({GeoToken::symbol, std::string(1, c), line});
      ++i;
    }
  }
  return tokens;
}

// What each refused word does, for the message.
const char* refused_word(const std::string& w) {
  static const std::pair<const char*, const char*> kRefused[] = {
      {"System", "runs a shell command"},
      {"SystemCall", "runs a shell command"},
      {"NonBlockingSystemCall", "runs a shell command"},
      {"NonBlockingSystem", "runs a shell command"},
      {"OnelabRun", "runs a program"},
      {"Exit", "ends the process"},
      {"Abort", "ends the process"},
      {"CreateDir", "creates a folder"},
      {"DeleteFile", "deletes a file"},
      {"RenameFile", "renames a file"},
      {"Save", "writes a file"},
      {"Print", "writes a file"},
      {"SendToServer", "talks to another program"},
      {"Plugin", "runs a gmsh plugin"},
      {"GetEnv", "reads the environment"},
      {"GetValue", "asks for input"},
      {"GetString", "asks for input"},
      {"FileExists", "probes the file system"},
      {"AbsolutePath", "probes the file system"},
      {"DirName", "probes the file system"},
      {"Sleep", "waits"},
  };
  for (const auto& [name, what] : kRefused)
    if (w == name) return what;
  // Options naming programs or files gmsh may run or write (Solver.Executable0, General.TextEditor).
  if (w.find('.') != std::string::npos) {
    const std::string option = w.substr(0, w.find('['));
    static const char* kOptionParts[] = {"Solver.", "Executable", "Editor", "Browser", "Command", "FileName", "Save", "Socket"};
    for (const char* part : kOptionParts)
      if (option.find(part) != std::string::npos) return "sets an option that runs programs or writes files";
  }
  return nullptr;
}

bool reads_a_file(const std::string& w) {
  return w == "Include" || w == "Merge" || w == "MergeWithBoundingBox" || w == "ShapeFromFile" || w == "Open" ||
         w == "IncludeFile";
}

std::string refusal(const fs::path& file, std::size_t line, const std::string& what) {
  return located_message(file, line, what + "; refused (a model file may not run commands or reach outside its folder; "
                                            "pass --trust-geo if you trust it)");
}

bool inside(const fs::path& root, const fs::path& p) {
  const fs::path rel = p.lexically_relative(root);
  return !rel.empty() && *rel.begin() != ".." && !rel.is_absolute();
}

// `reading`: the files on the include path to this one (gmsh would follow a loop until it runs out
// of file handles); `seen`: every file checked, so a file included twice is read once.
Status check_script(const fs::path& file, const fs::path& root, int depth, std::set<fs::path>& seen,
                    std::set<fs::path>& reading) {
  if (depth > 16) return input_error(file.string() + ": Include nests more than 16 files deep; refused");
  auto text = read_text_file(file);
  if (!text) return text.error();
  const std::vector<GeoToken> tokens = tokenize(*text);
  for (std::size_t t = 0; t < tokens.size(); ++t) {
    const GeoToken& tok = tokens[t];
    if (tok.kind != GeoToken::word) continue;
    if (const char* what = refused_word(tok.text))
      return input_error(refusal(file, tok.line, fmt::format("'{}' {}", shown(tok.text), what)));
    if (tok.text == "Printf" || tok.text == "Sprintf") {
      // Printf(...) > "file" and >> "file" write files.
      std::size_t k = t + 1;
      int parens = 0;
      for (; k < tokens.size(); ++k) {
        if (tokens[k].text == "(" && tokens[k].kind == GeoToken::symbol) ++parens;
        if (tokens[k].text == ")" && tokens[k].kind == GeoToken::symbol && --parens == 0) break;
      }
      if (k + 1 < tokens.size() && tokens[k + 1].kind == GeoToken::symbol && tokens[k + 1].text == ">")
        return input_error(refusal(file, tok.line, "'Printf' into a file writes a file"));
      continue;
    }
    if (!reads_a_file(tok.text)) continue;
    std::size_t k = t + 1;
    if (k < tokens.size() && tokens[k].kind == GeoToken::symbol && tokens[k].text == "(") ++k;
    if (k >= tokens.size() || tokens[k].kind != GeoToken::string)
      return input_error(refusal(file, tok.line, fmt::format("'{}' of a computed path", tok.text)));
    const std::string& name = tokens[k].text;
    if (name.find('\0') != std::string::npos)
      return input_error(refusal(file, tok.line, fmt::format("'{}' of a path with a NUL character", tok.text)));
    fs::path target = name;
    if (target.is_relative()) target = file.parent_path() / target;
    std::error_code ec;
    const fs::path resolved = fs::weakly_canonical(target, ec);
    // The path itself is not shown: it may name a secret.
    if (ec || !inside(root, resolved))
      return input_error(refusal(file, tok.line, fmt::format("'{}' of a file outside the model's folder {}", tok.text,
                                                             root.string())));
    if (auto ok = check_input_file(resolved); !ok)
      return input_error(located_message(file, tok.line, fmt::format("'{}': {}", tok.text, ok.error().message)));
    std::string ext = resolved.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".msh") {
      if (auto ok = check_msh_header(resolved); !ok) return ok;
    } else if (ext != ".step" && ext != ".stp" && ext != ".igs" && ext != ".iges" && ext != ".brep" && ext != ".stl" &&
               ext != ".pos") {
      // Anything else is parsed as a script: check it too.
      if (reading.count(resolved))
        return input_error(located_message(
            file, tok.line, fmt::format("'{}' of {}, which is already being read (an include loop); refused", tok.text,
                                        resolved.filename().string())));
      if (seen.insert(resolved).second) {
        reading.insert(resolved);
        if (auto ok = check_script(resolved, root, depth + 1, seen, reading); !ok) return ok;
        reading.erase(resolved);
      }
    }
  }
  return Ok{};
}

}  // namespace

Status check_geo_script(const fs::path& file) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(fs::absolute(file), ec);
  if (ec) return input_error(file.string() + ": cannot open: " + ec.message());
  std::set<fs::path> seen{canonical}, reading{canonical};
  return check_script(canonical, canonical.parent_path(), 0, seen, reading);
}

Status check_msh_header(const fs::path& file) {
  auto ok = check_input_file(file);
  if (!ok) return ok;
  FILE* f = std::fopen(file.c_str(), "rb");
  if (!f) return input_error(file.string() + ": cannot open");
  int c = 0;
  while ((c = std::fgetc(f)) != EOF && std::isspace(c)) {
  }
  std::fclose(f);
  if (c != '$')
    return input_error(file.string() +
                       ": not a gmsh mesh file (a .msh starts with $MeshFormat); gmsh would run it as a script; refused");
  return check_msh_file_counts(file);
}

Status dry_run_geo(const fs::path& file, double seconds, const Callbacks& callbacks) {
  const pid_t child = ::fork();
  if (child < 0) return Ok{};  // no child: the merge runs without a limit
  if (child == 0) {
    // The child: parse and drop the model as the loader does (gmsh 4.8 frees some corrupt files'
    // models wrongly), then leave without running the parent's exit handlers or flushing its streams.
    // What the C library prints as it aborts is the parent's to report, in its own words.
    if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) ::dup2(null, STDERR_FILENO), ::dup2(null, STDOUT_FILENO);
    int code = 0;
    try {
      gmsh::merge(file.string());
    } catch (...) {
      code = 1;
    }
    try {
      gmsh::model::remove();
    } catch (...) {
    }
    ::_exit(code);
  }
  const auto started = std::chrono::steady_clock::now();
  const auto deadline = started + std::chrono::duration<double>(seconds);
  auto next_report = started + std::chrono::milliseconds(100);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(child, &status, WNOHANG);
    if (done == child) {
      if (WIFSIGNALED(status))
        return input_error(fmt::format("{}: gmsh crashed reading it (signal {}: {}); the file is corrupt or not what "
                                       "its extension says; refused",
                                       file.string(), WTERMSIG(status), ::strsignal(WTERMSIG(status))));
      return Ok{};
    }
    if (done < 0 && errno != EINTR) return Ok{};
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) break;
    if (now >= next_report) {
      next_report = now + std::chrono::milliseconds(100);
      try {
        callbacks.report_progress("read", -1);
      } catch (...) {
        // A cancel: the child goes first, and is reaped, whatever the callback threw.
        const std::string why = describe_current_exception();
        ::kill(child, SIGKILL);
        ::waitpid(child, &status, 0);
        return input_error(fmt::format("{}: stopped while gmsh was reading it ({}); nothing changed", file.string(), why));
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child, SIGKILL);
  ::waitpid(child, &status, 0);
  return input_error(fmt::format("{}: gmsh did not finish reading it in {:g} s (an endless loop?); stopped "
                                 "(raise the limit with --geo-time-limit)",
                                 file.string(), seconds));
}

}  // namespace dualblock
