#include "dualblock/io/msh_precheck.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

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
  bool nodes_seen_ = false;
  bool ended_ = false;  // the section's handler read its $End marker
  std::uint64_t node_min_ = 0, node_max_ = 0;
  std::vector<std::uint64_t> entities_[4];  // v4.1 entity tags per dimension, sorted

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

  // Strict readers: a token that is not what the format puts there is refused.
  std::uint64_t need_count(std::string_view what) {
    const std::size_t at = pos_;
    const auto v = count();
    if (!v) {
      pos_ = at;
      refuse(fmt::format("{}: expected a non-negative integer, found '{}'", what, shown(token())));
    }
    return *v;
  }
  std::int64_t need_int(std::string_view what) {
    const std::string_view t = token();
    std::int64_t v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc{} || r.ptr != t.data() + t.size())
      refuse(fmt::format("{}: expected an integer, found '{}'", what, shown(t)));
    return v;
  }
  void need_numbers(std::uint64_t n, std::string_view what) {
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::string_view t = token();
      double v = 0;
      const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
      if (t.empty() || r.ec != std::errc{} || r.ptr != t.data() + t.size())
        refuse(fmt::format("{}: expected a number, found '{}'", what, shown(t)));
    }
  }
  // The section's data must end where its counts say: the next token is its $End marker.
  void need_end(std::string_view section) {
    const std::string end = "$End" + std::string(section.substr(1));
    const std::size_t at = pos_;
    const std::string_view t = token();
    ended_ = true;
    if (t != end) {
      pos_ = at;
      refuse(fmt::format("{}: its counts end here but '{}' follows, not {} (a count does not match the data, or the "
                         "version line does not match the layout)",
                         section, shown(t.substr(0, 40)), end));
    }
  }
  void check_node_tag(std::uint64_t tag, std::string_view what) const {
    if (!nodes_seen_) refuse(fmt::format("{}: elements come before $Nodes", what));
    if (tag < node_min_ || tag > node_max_)
      refuse(fmt::format("{}: node {} is outside the node tags [{}, {}] of $Nodes", what, tag, node_min_, node_max_));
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
  std::uint64_t need_size(std::string_view what) {
    const auto v = binary_size();
    if (!v) refuse(fmt::format("{}: cut short", what));
    return *v;
  }
  std::int32_t need_i32(std::string_view what) {
    const auto v = binary_value<std::int32_t>();
    if (!v) refuse(fmt::format("{}: cut short", what));
    return *v;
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
    // Other sections (gmsh reads them entry by entry) and those checked only in part: skip to their end.
    if (ended_) {
      ended_ = false;
    } else if (name.rfind("$End", 0) != 0) {
      const std::string end = "$End" + std::string(name.substr(1));
      // The marker as a whole word: "$Elemen" must not end at "$EndElements" (which skipped the real
      // section unchecked while gmsh read it and crashed).
      std::size_t e = s_.find(end, pos_);
      while (e != std::string_view::npos && e + end.size() < s_.size() &&
             !std::isspace(static_cast<unsigned char>(s_[e + end.size()])))
        e = s_.find(end, e + 1);
      if (e == std::string_view::npos) refuse(fmt::format("{} has no {}", shown(name.substr(0, 40)), end));
      pos_ = e + end.size();
    }
    return true;
  }

  void mesh_format() {
    const std::string_view v = token();
    static constexpr std::string_view kVersions[] = {"2", "2.0", "2.1", "2.2", "4", "4.0", "4.1"};
    if (std::find(std::begin(kVersions), std::end(kVersions), v) == std::end(kVersions))
      refuse(fmt::format("$MeshFormat: version '{}' is not one gmsh writes (2.2, 4.0 or 4.1)", shown(v.substr(0, 20))));
    version_ = v == "4.1" ? 4.1 : v[0] == '4' ? 4.0 : 2.2;
    binary_ = count().value_or(0) == 1;
    size_t_bytes_ = count().value_or(8);
    if (size_t_bytes_ != 4 && size_t_bytes_ != 8) refuse(fmt::format("$MeshFormat data size {} is neither 4 nor 8", size_t_bytes_));
    if (binary_ && !v41() && version_ > 3)
      refuse("$MeshFormat: binary version 4.0 is not read; save it as 4.1 (gmsh FILE -save -format msh41)");
    if (binary_) {
      skip_line();
      if (binary_value<std::int32_t>().value_or(0) != 1)
        refuse("$MeshFormat: binary, but the marker after the version line is not the integer 1 (the data is ASCII, or "
               "written on a machine of the other byte order)");
    }
  }

  bool v41() const { return version_ >= 4.05; }

  void nodes() {
    if (version_ < 3) return v2_nodes();
    if (binary_) return binary_nodes();
    if (!v41()) return v40_nodes();
    const std::uint64_t blocks = need_count("$Nodes (entity blocks)"), total = need_count("$Nodes (nodes)");
    bound(blocks, 8, "$Nodes (entity blocks)");
    bound(total, 8, "$Nodes");
    node_min_ = need_count("$Nodes (smallest tag)"), node_max_ = need_count("$Nodes (largest tag)");
    if (total > 0 && node_min_ > node_max_)
      refuse(fmt::format("$Nodes: smallest tag {} is above the largest {}", node_min_, node_max_));
    std::uint64_t seen = 0;
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const std::string what = fmt::format("$Nodes block {}", b + 1);
      const std::uint64_t dim = need_count(what), tag = need_count(what), parametric = need_count(what), n = need_count(what);
      if (dim > 3 || parametric > 1) refuse(fmt::format("{}: dimension {} / parametric {} out of range", what, dim, parametric));
      bound(n, 8, fmt::format("{} (entity {} of dimension {})", what, tag, dim));
      if (n > total - seen) refuse(fmt::format("{}: its {} nodes exceed the {} $Nodes declares", what, n, total));
      seen += n;
      for (std::uint64_t i = 0; i < n; ++i) {
        const std::uint64_t t = need_count(what + " (node tag)");
        if (t < node_min_ || t > node_max_)
          refuse(fmt::format("{}: node tag {} is outside [{}, {}]", what, t, node_min_, node_max_));
      }
      need_numbers(n * (3 + (parametric ? dim : 0)), what + " (coordinates)");
    }
    if (seen != total) refuse(fmt::format("$Nodes: its blocks hold {} nodes, not the {} it declares", seen, total));
    nodes_seen_ = true;
    need_end("$Nodes");
  }

  // Version 4.0: blocks "entity dim parametric n", then n lines "tag x y z [u v w]"; no tag range.
  void v40_nodes() {
    const std::uint64_t blocks = need_count("$Nodes (entity blocks)"), total = need_count("$Nodes (nodes)");
    bound(blocks, 8, "$Nodes (entity blocks)");
    bound(total, 8, "$Nodes");
    node_min_ = UINT64_MAX, node_max_ = 0;
    std::uint64_t seen = 0;
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const std::string what = fmt::format("$Nodes block {}", b + 1);
      const std::uint64_t tag = need_count(what), dim = need_count(what), parametric = need_count(what), n = need_count(what);
      if (dim > 3 || parametric > 1) refuse(fmt::format("{}: dimension {} / parametric {} out of range", what, dim, parametric));
      bound(n, 8, fmt::format("{} (entity {} of dimension {})", what, tag, dim));
      if (n > total - seen) refuse(fmt::format("{}: its {} nodes exceed the {} $Nodes declares", what, n, total));
      seen += n;
      for (std::uint64_t i = 0; i < n; ++i) {
        const std::uint64_t t = need_count(what + " (node tag)");
        node_min_ = std::min(node_min_, t), node_max_ = std::max(node_max_, t);
        need_numbers(3 + (parametric ? dim : 0), what + " (coordinates)");
      }
    }
    if (seen != total) refuse(fmt::format("$Nodes: its blocks hold {} nodes, not the {} it declares", seen, total));
    if (total == 0) node_min_ = 1, node_max_ = 0;
    nodes_seen_ = true;
    need_end("$Nodes");
  }

  void v2_nodes() {
    const std::uint64_t n = need_count("$Nodes (nodes)");
    bound(n, binary_ ? 28 : 8, "$Nodes (nodes)");
    node_min_ = UINT64_MAX, node_max_ = 0;
    if (binary_) skip_line();
    for (std::uint64_t i = 0; binary_ && i < n; ++i) {
      const std::int32_t t = need_i32("$Nodes (node tag)");
      if (t < 0) refuse(fmt::format("$Nodes: node tag {} is negative", t));
      node_min_ = std::min<std::uint64_t>(node_min_, t), node_max_ = std::max<std::uint64_t>(node_max_, t);
      if (!binary_skip(3, 8)) refuse("$Nodes: coordinates cut short");
    }
    for (std::uint64_t i = 0; !binary_ && i < n; ++i) {
      const std::uint64_t t = need_count("$Nodes (node tag)");
      node_min_ = std::min(node_min_, t), node_max_ = std::max(node_max_, t);
      need_numbers(3, "$Nodes (coordinates)");
    }
    if (n == 0) node_min_ = 1, node_max_ = 0;
    nodes_seen_ = true;
    need_end("$Nodes");
  }

  void binary_nodes() {
    const auto blocks = binary_size(), total = binary_size(), min = binary_size(), max = binary_size();
    if (!blocks || !total || !min || !max) refuse("$Nodes: its header is cut short");
    bound(*blocks, 20, "$Nodes (entity blocks)");
    bound(*total, 32, "$Nodes");
    node_min_ = *min, node_max_ = *max;
    if (*total > 0 && node_min_ > node_max_)
      refuse(fmt::format("$Nodes: smallest tag {} is above the largest {}", node_min_, node_max_));
    std::uint64_t seen = 0;
    for (std::uint64_t b = 0; b < *blocks; ++b) {
      const std::string what = fmt::format("$Nodes block {}", b + 1);
      const auto dim = binary_value<std::int32_t>(), tag = binary_value<std::int32_t>(),
                 parametric = binary_value<std::int32_t>();
      const auto n = binary_size();
      if (!dim || !tag || !parametric || !n) refuse(what + ": cut short");
      if (*dim < 0 || *dim > 3 || *parametric < 0 || *parametric > 1)
        refuse(fmt::format("{}: dimension {} / parametric {} out of range", what, *dim, *parametric));
      bound(*n, size_t_bytes_ + 24, fmt::format("{} (entity {} of dimension {})", what, *tag, *dim));
      if (*n > *total - seen) refuse(fmt::format("{}: its {} nodes exceed the {} $Nodes declares", what, *n, *total));
      seen += *n;
      for (std::uint64_t i = 0; i < *n; ++i) {
        const std::uint64_t t = need_size(what);
        if (t < node_min_ || t > node_max_)
          refuse(fmt::format("{}: node tag {} is outside [{}, {}]", what, t, node_min_, node_max_));
      }
      if (!binary_skip(*n, 8 * (3 + (*parametric ? *dim : 0)))) refuse(what + ": coordinates cut short");
    }
    if (seen != *total) refuse(fmt::format("$Nodes: its blocks hold {} nodes, not the {} it declares", seen, *total));
    nodes_seen_ = true;
    need_end("$Nodes");
  }

  void elements() {
    if (version_ < 3) return v2_elements();
    if (binary_) return binary_elements();
    // 4.1 adds the smallest and largest tag to the header, and puts a block's dimension before its entity.
    const std::uint64_t blocks = need_count("$Elements (entity blocks)"), total = need_count("$Elements (elements)");
    bound(blocks, 8, "$Elements (entity blocks)");
    bound(total, 4, "$Elements");
    if (v41()) need_count("$Elements (smallest tag)"), need_count("$Elements (largest tag)");
    std::uint64_t seen = 0;
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const std::string what = fmt::format("$Elements block {}", b + 1);
      std::uint64_t dim = need_count(what), tag = need_count(what);
      if (!v41()) std::swap(dim, tag);
      const std::uint64_t type = need_count(what), n = need_count(what);
      const int per = nodes_of_type(type);
      if (dim > 3) refuse(fmt::format("{}: dimension {} out of range", what, dim));
      if (per == 0) refuse(fmt::format("{}: element type {} is not one dualblock reads (1-31)", what, type));
      bound(n, 2 * (1 + per), fmt::format("{} (entity {}, type {})", what, tag, type));
      if (n > total - seen) refuse(fmt::format("{}: its {} elements exceed the {} $Elements declares", what, n, total));
      seen += n;
      for (std::uint64_t e = 0; e < n; ++e) {
        need_count(what + " (element tag)");
        for (int k = 0; k < per; ++k) check_node_tag(need_count(what + " (node)"), what);
      }
    }
    if (seen != total) refuse(fmt::format("$Elements: its blocks hold {} elements, not the {} it declares", seen, total));
    need_end("$Elements");
  }

  void binary_elements() {
    const auto blocks = binary_size(), total = binary_size(), min = binary_size(), max = binary_size();
    if (!blocks || !total || !min || !max) refuse("$Elements: its header is cut short");
    bound(*blocks, 12 + size_t_bytes_, "$Elements (entity blocks)");
    bound(*total, 2 * size_t_bytes_, "$Elements");
    std::uint64_t seen = 0;
    for (std::uint64_t b = 0; b < *blocks; ++b) {
      const std::string what = fmt::format("$Elements block {}", b + 1);
      const auto dim = binary_value<std::int32_t>(), tag = binary_value<std::int32_t>(),
                 type = binary_value<std::int32_t>();
      const auto n = binary_size();
      if (!dim || !tag || !type || !n) refuse(what + ": cut short");
      const int per = nodes_of_type(static_cast<std::uint32_t>(*type));
      if (*dim < 0 || *dim > 3) refuse(fmt::format("{}: dimension {} out of range", what, *dim));
      if (per == 0) refuse(fmt::format("{}: element type {} is not one dualblock reads (1-31)", what, *type));
      bound(*n, size_t_bytes_ * (1 + per), fmt::format("{} (entity {}, type {})", what, *tag, *type));
      if (*n > *total - seen) refuse(fmt::format("{}: its {} elements exceed the {} $Elements declares", what, *n, *total));
      seen += *n;
      for (std::uint64_t e = 0; e < *n; ++e) {
        need_size(what);
        for (int k = 0; k < per; ++k) check_node_tag(need_size(what), what);
      }
    }
    if (seen != *total) refuse(fmt::format("$Elements: its blocks hold {} elements, not the {} it declares", seen, *total));
    need_end("$Elements");
  }

  void v2_elements() {
    const std::uint64_t n = need_count("$Elements (elements)");
    bound(n, binary_ ? 16 : 8, "$Elements");
    if (binary_) return v2_binary_elements(n);
    for (std::uint64_t e = 0; e < n; ++e) {
      const std::uint64_t tag = need_count("$Elements (element tag)"), type = need_count("$Elements (element type)");
      const std::string what = fmt::format("$Elements element {}", tag);
      const std::uint64_t tags = need_count(what + " (tag count)");
      bound(tags, 2, what + " (its tag count)");
      const int per = nodes_of_type(type);
      if (per == 0) refuse(fmt::format("{}: element type {} is not one dualblock reads (1-31)", what, type));
      for (std::uint64_t k = 0; k < tags; ++k) need_int(what + " (tag)");
      for (int k = 0; k < per; ++k) check_node_tag(need_count(what + " (node)"), what);
    }
    need_end("$Elements");
  }

  // Headers (type, elements following, tags) each followed by that many int records.
  void v2_binary_elements(std::uint64_t total) {
    skip_line();
    for (std::uint64_t seen = 0; seen < total;) {
      const auto type = binary_value<std::int32_t>(), follow = binary_value<std::int32_t>(),
                 tags = binary_value<std::int32_t>();
      if (!type || !follow || !tags) refuse("$Elements: an element header is cut short");
      if (*follow <= 0 || *tags < 0) refuse(fmt::format("$Elements header: {} elements, {} tags", *follow, *tags));
      const int per = nodes_of_type(static_cast<std::uint32_t>(*type));
      if (per == 0) refuse(fmt::format("$Elements header: element type {} is not one dualblock reads (1-31)", *type));
      const std::uint64_t record = 4 * (1 + static_cast<std::uint64_t>(*tags) + per);
      bound(static_cast<std::uint64_t>(*follow), record, fmt::format("$Elements header (type {}, {} tags)", *type, *tags));
      if (static_cast<std::uint64_t>(*follow) > total - seen)
        refuse(fmt::format("$Elements header: {} elements exceed the {} declared", *follow, total));
      for (std::int32_t e = 0; e < *follow; ++e) {
        if (!binary_skip(1 + static_cast<std::uint64_t>(*tags), 4)) refuse("$Elements: an element is cut short");
        for (int k = 0; k < per; ++k) {
          const std::int32_t node = need_i32("$Elements (node)");
          if (node < 0) refuse(fmt::format("$Elements: node {} is negative", node));
          check_node_tag(static_cast<std::uint64_t>(node), "$Elements");
        }
      }
      seen += static_cast<std::uint64_t>(*follow);
    }
    need_end("$Elements");
  }

  void entities() {
    if (version_ < 3) return;
    if (binary_) return binary_entities();
    std::uint64_t counts[4];
    static constexpr const char* kKinds[] = {"points", "curves", "surfaces", "volumes"};
    for (int d = 0; d < 4; ++d) counts[d] = need_count(fmt::format("$Entities ({})", kKinds[d]));
    for (int d = 0; d < 4; ++d) bound(counts[d], 8, fmt::format("$Entities ({})", kKinds[d]));
    for (int d = 0; d < 4; ++d)
      for (std::uint64_t i = 0; i < counts[d]; ++i) {
        const std::int64_t tag = need_int(fmt::format("$Entities {}", kKinds[d]));
        const std::string what = fmt::format("$Entities {} {}", kKinds[d], tag);
        need_numbers(d == 0 && v41() ? 3 : 6, what);  // 4.0 gives points a box too
        const std::uint64_t physicals = need_count(what + " (physical tags)");
        bound(physicals, 2, what + " (physical tags)");
        for (std::uint64_t k = 0; k < physicals; ++k) need_int(what + " (physical tag)");
        entities_[d].push_back(static_cast<std::uint64_t>(tag < 0 ? -tag : tag));
        if (d == 0) continue;
        const std::uint64_t bounding = need_count(what + " (bounding entities)");
        bound(bounding, 2, what + " (bounding entities)");
        for (std::uint64_t k = 0; k < bounding; ++k) check_entity(d - 1, need_int(what + " (bounding entity)"), what);
      }
    need_end("$Entities");
  }

  void check_entity(int dim, std::int64_t tag, const std::string& what) const {
    const std::uint64_t t = static_cast<std::uint64_t>(tag < 0 ? -tag : tag);
    if (std::find(entities_[dim].begin(), entities_[dim].end(), t) == entities_[dim].end())
      refuse(fmt::format("{}: bounding entity {} of dimension {} is not in $Entities", what, tag, dim));
  }

  void binary_entities() {
    std::uint64_t counts[4];
    static constexpr const char* kKinds[] = {"points", "curves", "surfaces", "volumes"};
    for (int d = 0; d < 4; ++d) counts[d] = need_size(fmt::format("$Entities ({})", kKinds[d]));
    for (int d = 0; d < 4; ++d) bound(counts[d], 28, fmt::format("$Entities ({})", kKinds[d]));
    for (int d = 0; d < 4; ++d)
      for (std::uint64_t i = 0; i < counts[d]; ++i) {
        const std::int32_t tag = need_i32(fmt::format("$Entities {}", kKinds[d]));
        const std::string what = fmt::format("$Entities {} {}", kKinds[d], tag);
        if (!binary_skip(d == 0 ? 3 : 6, 8)) refuse(what + ": cut short");
        const std::uint64_t physicals = need_size(what + " (physical tags)");
        bound(physicals, 4, what + " (physical tags)");
        if (!binary_skip(physicals, 4)) refuse(what + ": cut short");
        entities_[d].push_back(static_cast<std::uint64_t>(tag < 0 ? -static_cast<std::int64_t>(tag) : tag));
        if (d == 0) continue;
        const std::uint64_t bounding = need_size(what + " (bounding entities)");
        bound(bounding, 4, what + " (bounding entities)");
        for (std::uint64_t k = 0; k < bounding; ++k) check_entity(d - 1, need_i32(what + " (bounding entity)"), what);
      }
    need_end("$Entities");
  }

  // "dim tag \"name\"" per line; gmsh 4.8 crashes on a dimension outside 0-3.
  void physical_names() {
    const std::uint64_t n = need_count("$PhysicalNames (names)");
    bound(n, 6, "$PhysicalNames");
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::uint64_t dim = need_count("$PhysicalNames (dimension)");
      if (dim > 3) refuse(fmt::format("$PhysicalNames: dimension {} is not 0-3", dim));
      need_int("$PhysicalNames (tag)");
      skip_space();
      if (pos_ >= s_.size() || s_[pos_] != '"') refuse("$PhysicalNames: a name must be in double quotes");
      const std::size_t close = s_.find('"', pos_ + 1);
      const std::size_t nl = s_.find('\n', pos_);
      if (close == std::string_view::npos || (nl != std::string_view::npos && close > nl))
        refuse("$PhysicalNames: a name's closing quote is missing");
      pos_ = close + 1;
    }
    need_end("$PhysicalNames");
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
