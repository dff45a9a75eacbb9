#include "dualblock/io/msh_precheck.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <optional>

#include <fmt/format.h>

#include "dualblock/io/text_scanner.h"

namespace dualblock {

namespace {

// Nodes of gmsh's element types 1-31 (GmshDefines.h); 0: unknown (the rest of the section is left to gmsh).
constexpr int kNodesPerType[] = {0,  2,  3,  4,  4,  8,  6,  5,  3, 6,  9,  10, 27, 18, 14, 1,
                                 8,  20, 15, 13, 9,  10, 12, 15, 15, 21, 4, 5,  6,  20, 35, 56};

int nodes_of_type(std::uint64_t type) {
  return type < std::size(kNodesPerType) ? kNodesPerType[type] : 0;
}

// Refused counts end the check by throwing; the entry points turn it into an input error.
struct Refusal {
  std::size_t offset;
  std::string message;
};

class Checker {
 public:
  explicit Checker(std::string_view bytes) : s_(bytes) {}

  void run() {
    while (next_section()) {
    }
  }

 private:
  std::string_view s_;
  std::size_t pos_ = 0;
  double version_ = 4.1;
  bool binary_ = false;
  std::size_t size_t_bytes_ = 8;

  std::size_t left() const { return s_.size() - pos_; }

  [[noreturn]] void refuse(std::string message) const { throw Refusal{pos_, std::move(message)}; }

  // A declared count whose items take at least `min_bytes` each must fit in what is left.
  void bound(std::uint64_t count, std::size_t min_bytes, std::string_view what) const {
    if (count > left() / std::max<std::size_t>(min_bytes, 1))
      refuse(fmt::format("{}: {} declared, more than the {} bytes after it can hold; refused (the file is truncated "
                         "or corrupt)", what, count, left()));
  }

  void skip_space() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }

  std::string_view token() {
    skip_space();
    const std::size_t b = pos_;
    while (pos_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    return s_.substr(b, pos_ - b);
  }

  // A non-negative integer token; none (a float, a word, the end): the rest is gmsh's to reject.
  std::optional<std::uint64_t> count() {
    const std::string_view t = token();
    std::uint64_t v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc{} || r.ptr != t.data() + t.size()) return std::nullopt;
    return v;
  }

  bool skip_tokens(std::uint64_t n) {
    for (std::uint64_t i = 0; i < n; ++i)
      if (token().empty()) return false;
    return true;
  }

  void skip_line() {
    const std::size_t nl = s_.find('\n', pos_);
    pos_ = nl == std::string_view::npos ? s_.size() : nl + 1;
  }

  template <class T>
  std::optional<T> binary_value() {
    if (left() < sizeof(T)) return std::nullopt;
    T v;
    std::memcpy(&v, s_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::optional<std::uint64_t> binary_size() {
    if (size_t_bytes_ == 4) {
      auto v = binary_value<std::uint32_t>();
      return v ? std::optional<std::uint64_t>(*v) : std::nullopt;
    }
    return binary_value<std::uint64_t>();
  }
  bool binary_skip(std::uint64_t count, std::size_t item_bytes) {
    if (count > left() / item_bytes) return false;
    pos_ += count * item_bytes;
    return true;
  }

  bool next_section() {
    const std::size_t at = s_.find('$', pos_);
    if (at == std::string_view::npos) return false;
    pos_ = at;
    const std::string_view name = token();
    skip_line();
    if (name == "$MeshFormat") mesh_format();
    else if (name == "$Nodes") nodes();
    else if (name == "$Elements") elements();
    else if (name == "$Entities") entities();
    else if (name == "$PhysicalNames") physical_names();
    else if (name == "$NodeData" || name == "$ElementData" || name == "$ElementNodeData") data();
    // Other sections: gmsh reads them entry by entry; skip to their end.
    if (name.rfind("$End", 0) != 0) {
      const std::string end = "$End" + std::string(name.substr(1));
      const std::size_t e = s_.find(end, pos_);
      pos_ = e == std::string_view::npos ? s_.size() : e + end.size();
    }
    return true;
  }

  void mesh_format() {
    const std::string_view v = token();
    version_ = std::atof(std::string(v).c_str());
    binary_ = count().value_or(0) == 1;
    size_t_bytes_ = count().value_or(8);
    if (size_t_bytes_ != 4 && size_t_bytes_ != 8) refuse(fmt::format("$MeshFormat data size {} is neither 4 nor 8", size_t_bytes_));
    if (binary_) {
      skip_line();
      if (binary_value<std::int32_t>().value_or(1) != 1) binary_ = false, version_ = 0;  // other endianness: counts unchecked
    }
  }

  bool v41() const { return version_ >= 4.05; }

  void nodes() {
    if (version_ < 3) return v2_counted("$Nodes", "nodes", 8, binary_ ? 28 : 8);
    if (binary_) return v41() ? binary_nodes() : void();
    const auto blocks = count(), total = count();
    if (!blocks || !total) return;
    bound(*blocks, 8, "$Nodes (entity blocks)");
    bound(*total, 8, "$Nodes");
    if (!v41()) return;
    skip_tokens(2);
    for (std::uint64_t b = 0; b < *blocks; ++b) {
      const auto dim = count(), tag = count(), parametric = count(), n = count();
      if (!dim || !tag || !parametric || !n) return;
      bound(*n, 8, fmt::format("$Nodes block {} (entity {} of dimension {})", b + 1, *tag, *dim));
      const std::uint64_t per_node = 1 + 3 + (*parametric ? std::min<std::uint64_t>(*dim, 3) : 0);
      if (!skip_tokens(*n * per_node)) return;
    }
  }

  void binary_nodes() {
    const auto blocks = binary_size(), total = binary_size();
    if (!blocks || !total) return;
    bound(*blocks, 20, "$Nodes (entity blocks)");
    bound(*total, 32, "$Nodes");
    if (!binary_skip(2, size_t_bytes_)) return;
    for (std::uint64_t b = 0; b < *blocks; ++b) {
      const auto dim = binary_value<std::int32_t>(), tag = binary_value<std::int32_t>(),
                 parametric = binary_value<std::int32_t>();
      const auto n = binary_size();
      if (!dim || !tag || !parametric || !n) return;
      bound(*n, size_t_bytes_ + 24, fmt::format("$Nodes block {} (entity {} of dimension {})", b + 1, *tag, *dim));
      const std::uint64_t doubles = 3 + (*parametric ? std::clamp(*dim, 0, 3) : 0);
      if (!binary_skip(*n, size_t_bytes_ + 8 * doubles)) return;
    }
  }

  void elements() {
    if (version_ < 3) return v2_elements();
    if (binary_) return v41() ? binary_elements() : void();
    const auto blocks = count(), total = count();
    if (!blocks || !total) return;
    bound(*blocks, 8, "$Elements (entity blocks)");
    bound(*total, 4, "$Elements");
    if (!v41()) return;
    skip_tokens(2);
    for (std::uint64_t b = 0; b < *blocks; ++b) {
      const auto dim = count(), tag = count(), type = count(), n = count();
      if (!dim || !tag || !type || !n) return;
      const int per = nodes_of_type(*type);
      bound(*n, 2 * (1 + std::max(per, 1)), fmt::format("$Elements block {} (entity {}, type {})", b + 1, *tag, *type));
      if (per == 0 || !skip_tokens(*n * (1 + per))) return;
    }
  }

  void binary_elements() {
    const auto blocks = binary_size(), total = binary_size();
    if (!blocks || !total) return;
    bound(*blocks, 12 + size_t_bytes_, "$Elements (entity blocks)");
    bound(*total, 2 * size_t_bytes_, "$Elements");
    if (!binary_skip(2, size_t_bytes_)) return;
    for (std::uint64_t b = 0; b < *blocks; ++b) {
      const auto dim = binary_value<std::int32_t>(), tag = binary_value<std::int32_t>(),
                 type = binary_value<std::int32_t>();
      const auto n = binary_size();
      if (!dim || !tag || !type || !n) return;
      const int per = nodes_of_type(static_cast<std::uint32_t>(*type));
      bound(*n, size_t_bytes_ * (1 + std::max(per, 1)), fmt::format("$Elements block {} (entity {}, type {})", b + 1, *tag, *type));
      if (per == 0 || !binary_skip(*n, size_t_bytes_ * (1 + per))) return;
    }
  }

  // Version 2: a count, then one record per line (ASCII) or of at least `binary_bytes`.
  void v2_counted(std::string_view section, std::string_view what, std::size_t ascii_bytes, std::size_t binary_bytes) {
    const auto n = count();
    if (!n) return;
    bound(*n, binary_ ? binary_bytes : ascii_bytes, fmt::format("{} ({})", section, what));
  }

  void v2_elements() {
    const auto n = count();
    if (!n) return;
    bound(*n, binary_ ? 16 : 8, "$Elements");
    if (binary_) return v2_binary_elements(*n);
    for (std::uint64_t e = 0; e < *n; ++e) {
      const auto tag = count(), type = count(), tags = count();
      if (!tag || !type || !tags) return;
      bound(*tags, 2, fmt::format("$Elements element {} (its tag count)", *tag));
      const int per = nodes_of_type(*type);
      if (per == 0 || !skip_tokens(*tags + per)) return;
    }
  }

  // Headers (type, elements following, tags) each followed by that many int records.
  void v2_binary_elements(std::uint64_t total) {
    skip_line();
    for (std::uint64_t seen = 0; seen < total;) {
      const auto type = binary_value<std::int32_t>(), follow = binary_value<std::int32_t>(),
                 tags = binary_value<std::int32_t>();
      if (!type || !follow || !tags || *follow <= 0 || *tags < 0) return;
      const int per = nodes_of_type(static_cast<std::uint32_t>(*type));
      if (per == 0) return;
      const std::uint64_t record = 4 * (1 + static_cast<std::uint64_t>(*tags) + per);
      bound(static_cast<std::uint64_t>(*follow), record, fmt::format("$Elements header (type {}, {} tags)", *type, *tags));
      if (!binary_skip(static_cast<std::uint64_t>(*follow), record)) return;
      seen += static_cast<std::uint64_t>(*follow);
    }
  }

  void entities() {
    if (!v41()) return;
    if (binary_) return binary_entities();
    std::uint64_t counts[4];
    for (auto& c : counts) {
      const auto v = count();
      if (!v) return;
      c = *v;
    }
    static constexpr const char* kKinds[] = {"points", "curves", "surfaces", "volumes"};
    for (int d = 0; d < 4; ++d) bound(counts[d], 8, fmt::format("$Entities ({})", kKinds[d]));
    for (int d = 0; d < 4; ++d)
      for (std::uint64_t i = 0; i < counts[d]; ++i) {
        const auto tag = count();
        if (!tag || !skip_tokens(d == 0 ? 3 : 6)) return;
        const std::string what = fmt::format("$Entities {} {}", kKinds[d], *tag);
        const auto physicals = count();
        if (!physicals) return;
        bound(*physicals, 2, what + " (physical tags)");
        if (!skip_tokens(*physicals)) return;
        if (d == 0) continue;
        const auto bounding = count();
        if (!bounding) return;
        bound(*bounding, 2, what + " (bounding entities)");
        if (!skip_tokens(*bounding)) return;
      }
  }

  void binary_entities() {
    std::uint64_t counts[4];
    for (auto& c : counts) {
      const auto v = binary_size();
      if (!v) return;
      c = *v;
    }
    static constexpr const char* kKinds[] = {"points", "curves", "surfaces", "volumes"};
    for (int d = 0; d < 4; ++d) bound(counts[d], 28, fmt::format("$Entities ({})", kKinds[d]));
    for (int d = 0; d < 4; ++d)
      for (std::uint64_t i = 0; i < counts[d]; ++i) {
        const auto tag = binary_value<std::int32_t>();
        if (!tag || !binary_skip(d == 0 ? 3 : 6, 8)) return;
        const std::string what = fmt::format("$Entities {} {}", kKinds[d], *tag);
        const auto physicals = binary_size();
        if (!physicals) return;
        bound(*physicals, 4, what + " (physical tags)");
        if (!binary_skip(*physicals, 4)) return;
        if (d == 0) continue;
        const auto bounding = binary_size();
        if (!bounding) return;
        bound(*bounding, 4, what + " (bounding entities)");
        if (!binary_skip(*bounding, 4)) return;
      }
  }

  void physical_names() {
    const auto n = count();
    if (n) bound(*n, 6, "$PhysicalNames");
  }

  // $NodeData and kin: string tags, real tags, integer tags (time step, components, entities, ...).
  void data() {
    const auto strings = count();
    if (!strings) return;
    bound(*strings, 3, "data section (string tags)");
    skip_line();
    for (std::uint64_t i = 0; i < *strings; ++i) skip_line();
    const auto reals = count();
    if (!reals) return;
    bound(*reals, 2, "data section (real tags)");
    if (!skip_tokens(*reals)) return;
    const auto integers = count();
    if (!integers) return;
    bound(*integers, 2, "data section (integer tags)");
    std::uint64_t values[3] = {0, 0, 0};
    for (std::uint64_t i = 0; i < *integers; ++i) {
      const auto v = count();
      if (!v) return;
      if (i < 3) values[i] = *v;
    }
    bound(values[1], 2, "data section (components)");
    bound(values[2], 4, "data section (entries)");
  }
};

std::size_t line_of(std::string_view bytes, std::size_t offset) {
  offset = std::min(offset, bytes.size());
  return 1 + static_cast<std::size_t>(std::count(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

}  // namespace

Status check_msh_counts(std::string_view bytes, const std::string& name) {
  try {
    Checker(bytes).run();
  } catch (const Refusal& r) {
    return input_error(fmt::format("{}:{}: {}", name, line_of(bytes, r.offset), r.message));
  }
  return Ok{};
}

Status check_msh_file_counts(const std::filesystem::path& file) {
  auto bytes = read_text_file(file);
  if (!bytes.ok()) return bytes.error();
  return check_msh_counts(*bytes, file.string());
}

}  // namespace dualblock
