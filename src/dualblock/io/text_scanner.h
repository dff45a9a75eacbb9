#pragma once
#include <exception>
#include <new>
#include <utility>
// TextScanner: whitespace-separated tokens of a text held in memory, with 1-based line numbers so
// that readers can report "FILE:LINE: what is wrong". Shared by the ASCII mesh readers.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "dualblock/core/error.h"

namespace dualblock {

struct Token {
  std::string_view text;  // empty at the end of the input
  std::size_t line = 0;   // line of the token; at the end, the line of the last token read
  bool empty() const { return text.empty(); }
};

class TextScanner {
 public:
  // comment: a character that starts a comment running to the end of the line ('\0': none).
  explicit TextScanner(std::string_view text, char comment = '\0') : text_(text), comment_(comment) {}

  Token next();
  Token peek();
  bool at_end();                                           // only whitespace and comments are left
  bool exhausted() const { return pos_ >= text_.size(); }  // no character at all is left
  std::size_t line() const { return line_; }               // line of the current position
  std::size_t size() const { return text_.size(); }

  // The rest of the current line (no newline, no trailing '\r'); moves to the start of the next line.
  std::string_view take_line();

 private:
  void skip_space();

  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  std::size_t last_line_ = 1;  // line of the last token or line taken: where "the file ends"
  char comment_;
};

// Whole-token number parsing with std::from_chars; a leading '+' is accepted, "nan"/"inf" too.
bool parse_integer(std::string_view token, long long& out);
bool parse_real(std::string_view token, double& out);

// Case-insensitive ASCII comparison (file keywords).
bool iequals(std::string_view a, std::string_view b);

// A token made safe for an error message: at most 40 characters, non-printable bytes as '?'.
std::string shown(std::string_view token);

// "FILE:LINE: message".
std::string located_message(const std::filesystem::path& file, std::size_t line, std::string_view message);

// A model or journal must be a regular file (a link to one is fine): a FIFO would block the
// reader, a device (/dev/zero) never ends, a directory is no file. Checked before anything reads it.
// Errors (input): "FILE: no such file", "FILE: is a directory, not a file", "FILE: is not a regular
// file (a FIFO, device or socket)".
Status check_input_file(const std::filesystem::path& path);

// The whole file, read through one descriptor opened without blocking and checked to be a regular
// file (so a FIFO swapped in after check_input_file is refused too). Errors (input): "FILE: ...".
Expected<std::string> read_text_file(const std::filesystem::path& path);

// Thrown inside a reader and turned into an input_error at its boundary; never leaves a reader.
struct ParseFailure {
  std::size_t line;
  std::string message;
};

[[noreturn]] inline void fail_at(std::size_t line, std::string message) {
  throw ParseFailure{line, std::move(message)};
}

// Reads the file and runs Parser(text).parse() (a value, throwing ParseFailure), turning ParseFailure
// into "FILE:LINE: ..." input errors and anything else into an error naming the file: a reader's
// boundary never throws.
// The same on a text held in memory (`path` names it in messages): what the fuzz targets drive.
template <class Parser>
auto parse_text(std::string_view text, const std::filesystem::path& path)
    -> Expected<decltype(std::declval<Parser&>().parse())> {
  try {
    Parser parser(text);
    return parser.parse();
  } catch (const ParseFailure& f) {
    return input_error(located_message(path, f.line, f.message));
  } catch (const std::bad_alloc&) {
    return input_error(path.string() + ": not enough memory to read the file");
  } catch (const std::exception& e) {
    return internal_error(path.string() + ": unexpected failure while reading: " + e.what());
  } catch (...) {
    return internal_error(path.string() + ": unexpected failure while reading");
  }
}

template <class Parser>
auto parse_text_file(const std::filesystem::path& path) -> Expected<decltype(std::declval<Parser&>().parse())> {
  Expected<std::string> text = read_text_file(path);
  if (!text) return text.error();
  return parse_text<Parser>(*text, path);
}

// At most how many tokens a text of `size` characters can hold: caps reserve() against absurd counts.
inline std::size_t max_tokens(std::size_t size) { return size / 2 + 1; }

}  // namespace dualblock
