#include "dualblock/io/vtk_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dualblock/io/text_scanner.h"

namespace dualblock {

namespace {

constexpr int kVtkTetra = 10;

// Where an attribute block's tuples live.
enum class Assoc { dataset, points, cells };

constexpr std::array<std::string_view, 3> kColorNames = {"BND_VERTEX_COLOR", "BND_CURVE_COLOR", "BND_SURFACE_COLOR"};
constexpr std::array<std::string_view, 3> kFrameNames = {"FF_X_POS", "FF_Y_POS", "FF_Z_POS"};
constexpr std::array<std::string_view, 3> kQuatNames = {"quaternion_rep_X", "quaternion_rep_Y", "quaternion_rep_Z"};

bool is_string_type(std::string_view type) { return iequals(type, "string") || iequals(type, "utf8_string"); }

bool is_data_type(std::string_view type) {
  static constexpr std::array<std::string_view, 25> kTypes = {
      "bit",           "unsigned_char", "char",          "signed_char",   "unsigned_short",
      "short",         "unsigned_int",  "int",           "unsigned_long", "long",
      "float",         "double",        "vtkIdType",     "long_long",     "unsigned_long_long",
      "vtktypeint8",   "vtktypeuint8",  "vtktypeint16",  "vtktypeuint16", "vtktypeint32",
      "vtktypeuint32", "vtktypeint64",  "vtktypeuint64", "string",        "utf8_string"};
  return std::any_of(kTypes.begin(), kTypes.end(), [&](std::string_view t) { return iequals(t, type); });
}

// An integer value of a kept array; integral reals ("3.0") are accepted since some writers use float.
bool to_int(std::string_view token, int& out) {
  long long i = 0;
  if (parse_integer(token, i)) {
    if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max()) return false;
    out = static_cast<int>(i);
    return true;
  }
  double d = 0;
  if (!parse_real(token, d) || !std::isfinite(d) || d != std::floor(d) ||
      std::fabs(d) > static_cast<double>(std::numeric_limits<int>::max()))
    return false;
  out = static_cast<int>(d);
  return true;
}

class VtkParser {
 public:
  explicit VtkParser(std::string_view text) : sc_(text) {}

  RawTetMesh parse() {
    read_header();
    Assoc assoc = Assoc::dataset;
    std::size_t tuples = 0;
    for (;;) {
      const Token kw = sc_.next();
      if (kw.empty()) return finish(kw.line);
      const std::string_view k = kw.text;
      if (iequals(k, "FIELD")) {
        read_field(kw, assoc, tuples);
      } else if (iequals(k, "METADATA")) {
        skip_metadata();
      } else if (assoc != Assoc::dataset && read_attribute(kw, assoc, tuples)) {
        // done
      } else if (iequals(k, "POINTS") && !have_points_) {
        read_points(kw);
      } else if (iequals(k, "CELLS") && have_points_ && !have_cells_) {
        read_cells(kw);
      } else if (iequals(k, "CELL_TYPES") && have_cells_ && !have_types_) {
        read_cell_types(kw);
      } else if (iequals(k, "POINT_DATA") && have_types_) {
        tuples = header_count(kw, "the number of point values");
        if (tuples != mesh_.points.size())
          fail_at(kw.line,
                  fmt::format("POINT_DATA has {} values but the file has {} points", tuples, mesh_.points.size()));
        assoc = Assoc::points;
        point_data_line_ = kw.line;
      } else if (iequals(k, "CELL_DATA") && have_types_) {
        tuples = header_count(kw, "the number of cell values");
        const std::size_t cells = offsets_.size() - 1;
        if (tuples != cells)
          fail_at(kw.line, fmt::format("CELL_DATA has {} values but the file has {} cells", tuples, cells));
        assoc = Assoc::cells;
      } else {
        unexpected_keyword(kw, assoc);
      }
    }
  }

 private:
  [[noreturn]] void unexpected_keyword(const Token& kw, Assoc assoc) {
    const std::string_view k = kw.text;
    if (iequals(k, "POINTS") && have_points_) fail_at(kw.line, "a second POINTS section");
    if (iequals(k, "CELLS") && have_cells_) fail_at(kw.line, "a second CELLS section");
    if (iequals(k, "CELL_TYPES") && have_types_) fail_at(kw.line, "a second CELL_TYPES section");
    std::string expected;
    if (!have_points_) {
      expected = "'POINTS'";
    } else if (!have_cells_) {
      expected = "'CELLS'";
    } else if (!have_types_) {
      expected = "'CELL_TYPES'";
    } else if (assoc == Assoc::dataset) {
      expected = "'POINT_DATA' or 'CELL_DATA'";
    } else {
      expected = "'SCALARS', 'VECTORS', 'FIELD' (or another data array), 'POINT_DATA' or 'CELL_DATA'";
    }
    fail_at(kw.line, fmt::format("expected keyword {}, found '{}'", expected, shown(k)));
  }

  // --- header ---------------------------------------------------------------------------------

  void read_header() {
    if (sc_.size() == 0) fail_at(1, "the file is empty");
    const std::string_view first = sc_.take_line();
    constexpr std::string_view kMagic = "# vtk DataFile Version";
    if (first.substr(0, kMagic.size()) != kMagic) {
      if (sc_.at_end() && first.find_first_not_of(" \t\r") == std::string_view::npos) fail_at(1, "the file is empty");
      fail_at(1,
              fmt::format("not a legacy VTK file: expected '{}' on the first line, found '{}'", kMagic, shown(first)));
    }
    sc_.take_line();  // title: free text, possibly empty
    const Token format = sc_.next();
    if (format.empty()) fail_at(format.line, "expected 'ASCII' or 'BINARY', the file ends after the title");
    if (iequals(format.text, "BINARY")) fail_at(format.line, "binary VTK is not supported (save the file as ASCII)");
    if (!iequals(format.text, "ASCII"))
      fail_at(format.line, fmt::format("expected keyword 'ASCII', found '{}'", shown(format.text)));
    const Token dataset = sc_.next();
    if (dataset.empty()) fail_at(dataset.line, "expected keyword 'DATASET', the file ends after 'ASCII'");
    if (!iequals(dataset.text, "DATASET"))
      fail_at(dataset.line, fmt::format("expected keyword 'DATASET', found '{}'", shown(dataset.text)));
    const Token kind = sc_.next();
    if (kind.empty()) fail_at(dataset.line, "expected a dataset type after 'DATASET', the file ends");
    if (!iequals(kind.text, "UNSTRUCTURED_GRID"))
      fail_at(kind.line, fmt::format("only DATASET UNSTRUCTURED_GRID is supported, found '{}'", shown(kind.text)));
  }

  // --- header fields of a section -----------------------------------------------------------

  Token header_token(const Token& kw, std::string_view what) {
    const Token t = sc_.next();
    if (t.empty()) fail_at(kw.line, fmt::format("{}: expected {}, the file ends", shown(kw.text), what));
    return t;
  }

  std::size_t header_count(const Token& kw, std::string_view what) {
    const Token t = header_token(kw, what);
    long long n = 0;
    if (!parse_integer(t.text, n))
      fail_at(t.line, fmt::format("{}: expected {}, found '{}'", shown(kw.text), what, shown(t.text)));
    if (n < 0) fail_at(t.line, fmt::format("{}: negative count {}", shown(kw.text), n));
    return static_cast<std::size_t>(n);
  }

  std::string_view header_type(const Token& kw) {
    const Token t = header_token(kw, "a data type");
    if (!is_data_type(t.text))
      fail_at(t.line, fmt::format("{}: unknown data type '{}'", shown(kw.text), shown(t.text)));
    return t.text;
  }

  std::size_t product(const Token& kw, std::size_t a, std::size_t b) {
    if (a != 0 && b > std::numeric_limits<std::size_t>::max() / a)
      fail_at(kw.line, fmt::format("{}: {} x {} values is too many", shown(kw.text), a, b));
    return a * b;
  }

  // --- geometry -------------------------------------------------------------------------------

  void read_points(const Token& kw) {
    const std::size_t n = header_count(kw, "the number of points");
    header_type(kw);
    if (n > std::numeric_limits<std::uint32_t>::max() - 1)
      fail_at(kw.line, fmt::format("POINTS: {} points is more than this tool supports", n));
    mesh_.points.reserve(std::min(n, max_tokens(sc_.size()) / 3));
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 p;
      for (int c = 0; c < 3; ++c) {
        const Token t = sc_.next();
        if (t.empty()) fail_at(kw.line, fmt::format("expected {} points, the file ends after {}", n, i));
        if (!parse_real(t.text, p[c]))
          fail_at(t.line, fmt::format("expected a number for point {}, found '{}'", i, shown(t.text)));
      }
      mesh_.points.push_back(p);
    }
    have_points_ = true;
  }

  std::uint32_t vertex_index(const Token& t, std::size_t cell) {
    long long v = 0;
    if (!parse_integer(t.text, v))
      fail_at(t.line, fmt::format("cell {}: expected a vertex index, found '{}'", cell, shown(t.text)));
    if (v < 0) fail_at(t.line, fmt::format("cell {}: negative vertex index {}", cell, v));
    const std::size_t np = mesh_.points.size();
    if (static_cast<unsigned long long>(v) >= np) {
      if (np == 0) fail_at(t.line, fmt::format("cell {}: vertex index {} but the file has no points", cell, v));
      fail_at(t.line, fmt::format("cell {}: vertex index {} is out of range 0..{}", cell, v, np - 1));
    }
    return static_cast<std::uint32_t>(v);
  }

  void read_cells(const Token& kw) {
    cells_line_ = kw.line;
    const std::size_t n = header_count(kw, "the number of cells");
    const std::size_t size = header_count(kw, "the CELLS size");
    const Token next = sc_.peek();
    if (iequals(next.text, "OFFSETS")) {
      read_cells_offsets(n, size);
    } else {
      read_cells_legacy(kw, n, size);
    }
    if (offsets_.size() - 1 > std::numeric_limits<std::uint32_t>::max())
      fail_at(kw.line, "CELLS: more cells than this tool supports");
    have_cells_ = true;
  }

  // Legacy layout: per cell, its vertex count then the indices; size counts all of them.
  void read_cells_legacy(const Token& kw, std::size_t n, std::size_t size) {
    const std::size_t cap = max_tokens(sc_.size());
    offsets_.reserve(std::min(n, cap) + 1);
    conn_.reserve(std::min(size, cap));
    offsets_.push_back(0);
    std::size_t used = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Token t = sc_.next();
      if (t.empty()) fail_at(kw.line, fmt::format("expected {} cells, the file ends after {}", n, i));
      long long k = 0;
      if (!parse_integer(t.text, k))
        fail_at(t.line, fmt::format("cell {}: expected the number of vertices, found '{}'", i, shown(t.text)));
      if (k < 0) fail_at(t.line, fmt::format("cell {}: negative number of vertices {}", i, k));
      if (used >= size || static_cast<unsigned long long>(k) > size - used - 1) {
        fail_at(t.line,
                fmt::format("cell {} has {} vertices, more than the CELLS size {} leaves room for", i, k, size));
      }
      used += 1 + static_cast<std::size_t>(k);
      for (long long j = 0; j < k; ++j) {
        const Token v = sc_.next();
        if (v.empty()) fail_at(kw.line, fmt::format("expected {} cells, the file ends after {}", n, i));
        conn_.push_back(vertex_index(v, i));
      }
      offsets_.push_back(conn_.size());
    }
    if (used != size) fail_at(kw.line, fmt::format("CELLS size is {} but the {} cells hold {} values", size, n, used));
  }

  // VTK 5 layout: "CELLS n_offsets n_connectivity", then OFFSETS and CONNECTIVITY arrays.
  void read_cells_offsets(std::size_t n_offsets, std::size_t n_conn) {
    const Token off_kw = sc_.next();
    header_type(off_kw);
    const std::size_t cap = max_tokens(sc_.size());
    offsets_.reserve(std::min(n_offsets, cap) + 1);
    for (std::size_t i = 0; i < n_offsets; ++i) {
      const Token t = sc_.next();
      if (t.empty()) fail_at(off_kw.line, fmt::format("expected {} offsets, the file ends after {}", n_offsets, i));
      long long o = 0;
      if (!parse_integer(t.text, o))
        fail_at(t.line, fmt::format("OFFSETS: expected an integer, found '{}'", shown(t.text)));
      if (o < 0 || static_cast<unsigned long long>(o) > n_conn ||
          (!offsets_.empty() && static_cast<std::uint64_t>(o) < offsets_.back()))
        fail_at(t.line, fmt::format("OFFSETS: offset {} of cell {} is not in {}..{}", o, i,
                                    offsets_.empty() ? 0 : offsets_.back(), n_conn));
      if (i == 0 && o != 0) fail_at(t.line, fmt::format("OFFSETS: the first offset is {}, not 0", o));
      offsets_.push_back(static_cast<std::uint64_t>(o));
    }
    if (offsets_.empty()) offsets_.push_back(0);  // no cells
    if (offsets_.back() != n_conn)
      fail_at(off_kw.line, fmt::format("OFFSETS: the last offset is {} but CELLS gives {} connectivity entries",
                                       offsets_.back(), n_conn));
    const Token conn_kw = sc_.next();
    if (conn_kw.empty()) fail_at(off_kw.line, "expected keyword 'CONNECTIVITY', the file ends");
    if (!iequals(conn_kw.text, "CONNECTIVITY"))
      fail_at(conn_kw.line, fmt::format("expected keyword 'CONNECTIVITY', found '{}'", shown(conn_kw.text)));
    header_type(conn_kw);
    conn_.reserve(std::min(n_conn, cap));
    std::size_t cell = 0;
    for (std::size_t i = 0; i < n_conn; ++i) {
      const Token t = sc_.next();
      if (t.empty())
        fail_at(conn_kw.line, fmt::format("expected {} connectivity entries, the file ends after {}", n_conn, i));
      while (cell + 1 < offsets_.size() && offsets_[cell + 1] <= i) ++cell;
      conn_.push_back(vertex_index(t, cell));
    }
  }

  void read_cell_types(const Token& kw) {
    const std::size_t n = header_count(kw, "the number of cell types");
    const std::size_t cells = offsets_.size() - 1;
    if (n != cells)
      fail_at(kw.line,
              fmt::format("CELL_TYPES has {} entries but CELLS (line {}) has {} cells", n, cells_line_, cells));
    mesh_.tets.reserve(cells);
    tet_cells_.reserve(cells);
    for (std::size_t i = 0; i < n; ++i) {
      const Token t = sc_.next();
      if (t.empty()) fail_at(kw.line, fmt::format("expected {} cell types, the file ends after {}", n, i));
      long long type = 0;
      if (!parse_integer(t.text, type))
        fail_at(t.line, fmt::format("cell {}: expected a cell type, found '{}'", i, shown(t.text)));
      if (type < 0) fail_at(t.line, fmt::format("cell {}: negative cell type {}", i, type));
      if (type != kVtkTetra) continue;
      const std::size_t k = offsets_[i + 1] - offsets_[i];
      if (k != 4) fail_at(t.line, fmt::format("cell {} has type 10 (tetra) but {} vertices", i, k));
      const std::uint32_t* v = conn_.data() + offsets_[i];
      mesh_.tets.push_back({v[0], v[1], v[2], v[3]});
      tet_cells_.push_back(static_cast<std::uint32_t>(i));
    }
    mesh_.ignored_cells = cells - mesh_.tets.size();
    have_types_ = true;
    // The connectivity is no longer needed; only the cell count is.
    conn_ = {};
  }

  // --- attributes ---------------------------------------------------------------------------

  // One attribute of POINT_DATA/CELL_DATA; false when kw is not an attribute keyword.
  bool read_attribute(const Token& kw, Assoc assoc, std::size_t tuples) {
    const std::string_view k = kw.text;
    if (iequals(k, "SCALARS")) {
      const Token name = header_token(kw, "an array name");
      const std::string_view type = header_type(kw);
      std::size_t ncomp = 1;
      const Token p = sc_.peek();
      if (!p.empty() && p.line == name.line && !iequals(p.text, "LOOKUP_TABLE")) {
        ncomp = header_count(kw, "the number of components");
        if (ncomp == 0) fail_at(p.line, "SCALARS: 0 components");
      }
      if (iequals(sc_.peek().text, "LOOKUP_TABLE")) {
        const Token table = sc_.next();
        header_token(table, "a lookup table name");
      }
      take_array(kw, name.text, type, ncomp, tuples, assoc);
    } else if (iequals(k, "VECTORS") || iequals(k, "NORMALS")) {
      const Token name = header_token(kw, "an array name");
      take_array(kw, name.text, header_type(kw), 3, tuples, assoc);
    } else if (iequals(k, "TENSORS") || iequals(k, "TENSORS6")) {
      const Token name = header_token(kw, "an array name");
      take_array(kw, name.text, header_type(kw), iequals(k, "TENSORS") ? 9 : 6, tuples, assoc);
    } else if (iequals(k, "TEXTURE_COORDINATES")) {
      const Token name = header_token(kw, "an array name");
      const std::size_t dim = header_count(kw, "the texture dimension");
      take_array(kw, name.text, header_type(kw), dim, tuples, assoc);
    } else if (iequals(k, "COLOR_SCALARS")) {
      const Token name = header_token(kw, "an array name");
      const std::size_t ncomp = header_count(kw, "the number of components");
      skip_values(kw, name.text, product(kw, ncomp, tuples), false);
    } else if (iequals(k, "LOOKUP_TABLE")) {
      const Token name = header_token(kw, "a lookup table name");
      const std::size_t size = header_count(kw, "the lookup table size");
      skip_values(kw, name.text, product(kw, size, 4), false);
    } else if (iequals(k, "GLOBAL_IDS") || iequals(k, "PEDIGREE_IDS")) {
      const Token name = header_token(kw, "an array name");
      take_array(kw, name.text, header_type(kw), 1, tuples, assoc);
    } else {
      return false;
    }
    return true;
  }

  // "FIELD name k", then k arrays "name ncomp ntuples type" followed by their values.
  void read_field(const Token& kw, Assoc assoc, std::size_t tuples) {
    const Token name = header_token(kw, "a field name");
    const std::size_t k = header_count(kw, "the number of arrays");
    for (std::size_t a = 0; a < k; ++a) {
      const Token array = sc_.next();
      if (array.empty())
        fail_at(kw.line, fmt::format("FIELD {}: expected {} arrays, the file ends after {}", shown(name.text), k, a));
      if (array.text == "NULL_ARRAY") continue;
      const std::size_t ncomp = header_count(array, "the number of components");
      const std::size_t ntuples = header_count(array, "the number of tuples");
      const std::string_view type = header_type(array);
      if (assoc != Assoc::dataset && ntuples == tuples) {
        take_array(array, array.text, type, ncomp, ntuples, assoc, /*named_by_keyword=*/true);
      } else {
        skip_values(array, array.text, product(array, ncomp, ntuples), is_string_type(type), true);
      }
      if (iequals(sc_.peek().text, "METADATA")) {
        sc_.next();
        skip_metadata();
      }
    }
  }

  // A METADATA block (VTK >= 8) runs to the next blank line.
  void skip_metadata() {
    sc_.take_line();
    while (!sc_.exhausted()) {
      const std::string_view line = sc_.take_line();
      if (line.find_first_not_of(" \t\r") == std::string_view::npos) break;
    }
  }

  // Keeps the arrays this tool uses and skips the others. kw names the array's header (for
  // messages); named_by_keyword: kw.text is the array name itself (FIELD arrays).
  void take_array(const Token& kw, std::string_view name, std::string_view type, std::size_t ncomp, std::size_t tuples,
                  Assoc assoc, bool named_by_keyword = false) {
    const std::string label = named_by_keyword ? shown(name) : fmt::format("{} {}", kw.text, shown(name));
    if (!is_string_type(type)) {
      if (assoc == Assoc::points && ncomp == 1) {
        for (int c = 0; c < 3; ++c) {
          if (name == kColorNames[c]) {
            colors_[c] = read_ints(kw, label, tuples);
            return;
          }
        }
      }
      if (assoc == Assoc::points && ncomp == 3) {
        for (int c = 0; c < 3; ++c) {
          if (name == kFrameNames[c] || name == kQuatNames[c]) {
            auto& slot = name == kFrameNames[c] ? frames_[c] : quats_[c];
            slot = read_vec3s(kw, label, tuples);
            return;
          }
        }
      }
      if (assoc == Assoc::cells && ncomp == 1 && name == "sing_tet") {
        sing_tet_all_ = read_ints(kw, label, tuples);
        return;
      }
    }
    skip_values(kw, name, product(kw, ncomp, tuples), is_string_type(type), named_by_keyword);
  }

  [[noreturn]] void truncated(const Token& kw, std::string_view label, std::size_t expected, std::size_t done) {
    fail_at(kw.line, fmt::format("{}: expected {} values, the file ends after {}", label, expected, done));
  }

  std::vector<int> read_ints(const Token& kw, const std::string& label, std::size_t n) {
    std::vector<int> out;
    out.reserve(std::min(n, max_tokens(sc_.size())));
    for (std::size_t i = 0; i < n; ++i) {
      const Token t = sc_.next();
      if (t.empty()) truncated(kw, label, n, i);
      int v = 0;
      if (!to_int(t.text, v)) fail_at(t.line, fmt::format("{}: expected an integer, found '{}'", label, shown(t.text)));
      out.push_back(v);
    }
    return out;
  }

  std::vector<Vec3> read_vec3s(const Token& kw, const std::string& label, std::size_t n) {
    std::vector<Vec3> out;
    out.reserve(std::min(n, max_tokens(sc_.size()) / 3));
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 p;
      for (int c = 0; c < 3; ++c) {
        const Token t = sc_.next();
        if (t.empty()) truncated(kw, label, 3 * n, 3 * i + c);
        if (!parse_real(t.text, p[c]))
          fail_at(t.line, fmt::format("{}: expected a number, found '{}'", label, shown(t.text)));
      }
      out.push_back(p);
    }
    return out;
  }

  // Values of an unused array: still checked to be numbers, so that a wrong count is caught at the
  // first keyword it runs into rather than silently shifting everything after it.
  void skip_values(const Token& kw, std::string_view name, std::size_t count, bool strings,
                   bool named_by_keyword = false) {
    const std::string label = named_by_keyword ? shown(name) : fmt::format("{} {}", kw.text, shown(name));
    for (std::size_t i = 0; i < count; ++i) {
      const Token t = sc_.next();
      if (t.empty()) truncated(kw, label, count, i);
      double v = 0;
      if (!strings && !parse_real(t.text, v))
        fail_at(t.line, fmt::format("{}: expected a number, found '{}'", label, shown(t.text)));
    }
  }

  // --- result -------------------------------------------------------------------------------

  // last: the line where the file ends.
  RawTetMesh finish(std::size_t last) {
    if (!have_points_) fail_at(last, "the file ends before the POINTS section");
    if (!have_cells_) fail_at(last, "the file ends before the CELLS section");
    if (!have_types_) fail_at(last, "the file ends before the CELL_TYPES section");

    const std::size_t np = mesh_.points.size();
    if (colors_[0] || colors_[1] || colors_[2]) {
      VertexColors colors;
      colors.vertex = colors_[0] ? std::move(*colors_[0]) : std::vector<int>(np, 0);
      colors.curve = colors_[1] ? std::move(*colors_[1]) : std::vector<int>(np, 0);
      colors.surface = colors_[2] ? std::move(*colors_[2]) : std::vector<int>(np, 0);
      mesh_.colors = std::move(colors);
    }

    auto complete = [](const auto& set) { return set[0] && set[1] && set[2]; };
    auto any = [](const auto& set) { return set[0] || set[1] || set[2]; };
    auto* chosen = complete(frames_) ? &frames_ : complete(quats_) ? &quats_ : nullptr;
    if (chosen) {
      std::vector<std::array<Vec3, 3>> axes(np);
      for (std::size_t i = 0; i < np; ++i) axes[i] = {(*(*chosen)[0])[i], (*(*chosen)[1])[i], (*(*chosen)[2])[i]};
      mesh_.frame_axes = std::move(axes);
    } else if (any(frames_) || any(quats_)) {
      const bool ff = any(frames_);
      const auto& set = ff ? frames_ : quats_;
      const auto& names = ff ? kFrameNames : kQuatNames;
      std::string missing;
      for (int c = 0; c < 3; ++c) {
        if (set[c]) continue;
        if (!missing.empty()) missing += " and ";
        missing += names[c];
      }
      fail_at(point_data_line_, fmt::format("POINT_DATA: the frame field needs VECTORS {}, {} and {}; {} is missing",
                                            names[0], names[1], names[2], missing));
    }

    if (sing_tet_all_) {
      std::vector<int> sing(tet_cells_.size());
      for (std::size_t t = 0; t < tet_cells_.size(); ++t) sing[t] = (*sing_tet_all_)[tet_cells_[t]];
      mesh_.sing_tet = std::move(sing);
    }
    return std::move(mesh_);
  }

  TextScanner sc_;
  RawTetMesh mesh_;
  bool have_points_ = false, have_cells_ = false, have_types_ = false;
  std::size_t cells_line_ = 0, point_data_line_ = 0;
  std::vector<std::uint64_t> offsets_;  // per cell, its first entry in conn_; one more at the end
  std::vector<std::uint32_t> conn_;
  std::vector<std::uint32_t> tet_cells_;                   // the cell index of each kept tet
  std::array<std::optional<std::vector<int>>, 3> colors_;  // vertex, curve, surface
  std::array<std::optional<std::vector<Vec3>>, 3> frames_, quats_;
  std::optional<std::vector<int>> sing_tet_all_;  // per cell
};

}  // namespace

Expected<RawTetMesh> read_vtk(const std::filesystem::path& path) { return parse_text_file<VtkParser>(path); }

Expected<RawTetMesh> parse_vtk_text(std::string_view text, const std::string& name) {
  return parse_text<VtkParser>(text, name);
}

}  // namespace dualblock
