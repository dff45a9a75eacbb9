#include "dualblock/io/text_scanner.h"

#include <array>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dualblock {

namespace {

constexpr std::array<bool, 256> make_space_table() {
  std::array<bool, 256> t{};
  t[' '] = t['\t'] = t['\n'] = t['\r'] = t['\v'] = t['\f'] = true;
  return t;
}
constexpr std::array<bool, 256> kSpace = make_space_table();

inline bool is_space(char c) { return kSpace[static_cast<unsigned char>(c)]; }

// from_chars rejects a leading '+', which some writers emit.
inline std::string_view strip_plus(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  return s;
}

}  // namespace

void TextScanner::skip_space() {
  const std::size_t n = text_.size();
  while (pos_ < n) {
    const char c = text_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (is_space(c)) {
      ++pos_;
    } else if (comment_ != '\0' && c == comment_) {
      while (pos_ < n && text_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
}

Token TextScanner::next() {
  skip_space();
  const std::size_t start = pos_;
  const std::size_t n = text_.size();
  while (pos_ < n && !is_space(text_[pos_])) ++pos_;
  if (pos_ == start) return Token{{}, last_line_};
  last_line_ = line_;
  return Token{text_.substr(start, pos_ - start), line_};
}

Token TextScanner::peek() {
  const std::size_t pos = pos_, line = line_, last = last_line_;
  Token t = next();
  pos_ = pos;
  line_ = line;
  last_line_ = last;
  return t;
}

bool TextScanner::at_end() {
  skip_space();
  return pos_ >= text_.size();
}

std::string_view TextScanner::take_line() {
  const std::size_t start = pos_;
  if (pos_ < text_.size()) last_line_ = line_;
  const std::size_t nl = text_.find('\n', pos_);
  std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
  pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
  if (nl != std::string_view::npos) ++line_;
  if (end > start && text_[end - 1] == '\r') --end;
  return text_.substr(start, end - start);
}

bool parse_integer(std::string_view token, long long& out) {
  token = strip_plus(token);
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, out);
  return ec == std::errc() && ptr == end && !token.empty();
}

bool parse_real(std::string_view token, double& out) {
  token = strip_plus(token);
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, out, std::chars_format::general);
  if (ec == std::errc::result_out_of_range && ptr == end) {
    // Under- or overflow (1e-400, 1e400) is still a number: strtod gives the nearest value or +-inf.
    const std::string copy(token);
    out = std::strtod(copy.c_str(), nullptr);
    return true;
  }
  return ec == std::errc() && ptr == end && !token.empty();
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

std::string shown(std::string_view token) {
  constexpr std::size_t kMax = 40;
  std::string s;
  const std::size_t n = std::min(token.size(), kMax);
  s.reserve(n + 3);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    s.push_back(c >= 32 && c < 127 ? static_cast<char>(c) : '?');
  }
  if (token.size() > kMax) s += "...";
  return s;
}

std::string located_message(const std::filesystem::path& file, std::size_t line, std::string_view message) {
  std::string s = file.string();
  s += ':';
  s += std::to_string(line);
  s += ": ";
  s += message;
  return s;
}

namespace {
std::string regular_file_problem(const struct stat& st) {
  if (S_ISDIR(st.st_mode)) return "is a directory, not a file";
  if (S_ISFIFO(st.st_mode)) return "is not a regular file (a FIFO); refused";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "is not a regular file (a device); refused";
  if (S_ISSOCK(st.st_mode)) return "is not a regular file (a socket); refused";
  if (!S_ISREG(st.st_mode)) return "is not a regular file; refused";
  return {};
}
}  // namespace

namespace {
// What makes `path` no readable regular file (empty: nothing).
std::string input_file_problem(const std::filesystem::path& path) {
  if (path.string().find('\0') != std::string::npos) return "the path holds a NUL character";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return errno == ENOENT || errno == ENOTDIR ? "no such file" : std::strerror(errno);
  return regular_file_problem(st);
}
}  // namespace

Status check_input_file(const std::filesystem::path& path) {
  if (auto problem = input_file_problem(path); !problem.empty()) return input_error(path.string() + ": " + problem);
  return Ok{};
}

Expected<std::string> read_text_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  if (auto problem = input_file_problem(path); !problem.empty()) return input_error(name + ": cannot open: " + problem);
  // O_NONBLOCK: opening a FIFO put there since the check must not wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return input_error(name + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    return input_error(name + ": cannot open: " + reason);
  }
  if (auto problem = regular_file_problem(st); !problem.empty()) {
    ::close(fd);
    return input_error(name + ": " + problem);
  }
  std::string text;
  try {
    text.resize(static_cast<std::size_t>(st.st_size));
  } catch (const std::exception&) {
    ::close(fd);
    return input_error(name + ": not enough memory to read the file");
  }
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string reason = std::strerror(errno);
      ::close(fd);
      return input_error(name + ": cannot read the file: " + reason);
    }
    if (n == 0) break;  // the file shrank while we read
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  text.resize(got);
  return text;
}

}  // namespace dualblock
