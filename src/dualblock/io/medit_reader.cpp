#include "dualblock/io/medit_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include "dualblock/io/text_scanner.h"

namespace dualblock {

namespace {

// Sections that are read and dropped: how many values each entry holds (0: Dimension reals).
struct SkippedSection {
  std::string_view name;
  int per_entry;
};

constexpr std::array<SkippedSection, 26> kSkipped = {{
    {"Edges", 3},
    {"Quadrilaterals", 5},
    {"Hexahedra", 9},
    {"Prisms", 7},
    {"Pyramids", 6},
    {"EdgesP2", 4},
    {"TrianglesP2", 7},
    {"QuadrilateralsQ2", 10},
    {"TetrahedraP2", 11},
    {"HexahedraQ2", 28},
    {"Corners", 1},
    {"Ridges", 1},
    {"RequiredVertices", 1},
    {"RequiredEdges", 1},
    {"RequiredTriangles", 1},
    {"RequiredQuadrilaterals", 1},
    {"RequiredTetrahedra", 1},
    {"RequiredHexahedra", 1},
    {"Normals", 0},
    {"Tangents", 0},
    {"NormalAtVertices", 2},
    {"TangentAtVertices", 2},
    {"NormalAtTriangleVertices", 3},
    {"NormalAtQuadrilateralVertices", 3},
    {"TangentAtEdges", 3},
    {"ParallelVertices", 1},
}};

class MeditParser {
 public:
  explicit MeditParser(std::string_view text) : sc_(text, '#') {}

  RawTetMesh parse() {
    if (sc_.at_end()) fail_at(1, "the file is empty");
    const Token version = sc_.next();
    if (!iequals(version.text, "MeshVersionFormatted"))
      fail_at(version.line, fmt::format("expected keyword 'MeshVersionFormatted', found '{}'", shown(version.text)));
    const std::size_t v = count(version, "the format version");
    if (v < 1 || v > 4) fail_at(version.line, fmt::format("MeshVersionFormatted {} is not a known version (1..4)", v));

    for (;;) {
      const Token kw = sc_.next();
      if (kw.empty() || iequals(kw.text, "End")) break;  // End is customary but not always written
      const std::string_view k = kw.text;
      if (iequals(k, "Dimension")) {
        const std::size_t d = count(kw, "the dimension");
        if (d != 3) fail_at(kw.line, fmt::format("only Dimension 3 is supported, found {}", d));
      } else if (iequals(k, "Vertices")) {
        read_vertices(kw);
      } else if (iequals(k, "Tetrahedra")) {
        once(kw, have_tets_);
        read_elements<4>(kw, mesh_.tets, nullptr);
      } else if (iequals(k, "Triangles")) {
        once(kw, have_triangles_);
        read_elements<3>(kw, mesh_.triangles, &mesh_.triangle_refs);
      } else {
        const auto it =
            std::find_if(kSkipped.begin(), kSkipped.end(), [&](const SkippedSection& s) { return iequals(s.name, k); });
        if (it == kSkipped.end()) fail_at(kw.line, fmt::format("unknown section keyword '{}'", shown(k)));
        skip_section(kw, it->per_entry == 0 ? 3 : static_cast<std::size_t>(it->per_entry));
      }
    }

    // An element read before Vertices could only be checked now.
    if (pending_.line != 0 && pending_.index > static_cast<long long>(mesh_.points.size()))
      out_of_range(pending_.line, pending_.index, pending_.section, pending_.entry);
    return std::move(mesh_);
  }

 private:
  struct Pending {
    long long index = 0;
    std::size_t line = 0;  // 0: nothing pending
    std::size_t entry = 0;
    std::string_view section;
  };

  void once(const Token& kw, bool& seen) {
    if (seen) fail_at(kw.line, fmt::format("a second {} section", kw.text));
    seen = true;
  }

  std::size_t count(const Token& kw, std::string_view what) {
    const Token t = sc_.next();
    if (t.empty()) fail_at(kw.line, fmt::format("{}: expected {}, the file ends", kw.text, what));
    long long n = 0;
    if (!parse_integer(t.text, n))
      fail_at(t.line, fmt::format("{}: expected {}, found '{}'", kw.text, what, shown(t.text)));
    if (n < 0) fail_at(t.line, fmt::format("{}: negative count {}", kw.text, n));
    return static_cast<std::size_t>(n);
  }

  // The next value of entry `entry` (0-based) of a section of n entries.
  Token value(const Token& kw, std::size_t n, std::size_t entry) {
    const Token t = sc_.next();
    if (t.empty())
      fail_at(kw.line, fmt::format("expected {} entries in {}, the file ends after {}", n, kw.text, entry));
    return t;
  }

  long long integer(const Token& kw, const Token& t, std::size_t entry) {
    long long i = 0;
    if (!parse_integer(t.text, i))
      fail_at(t.line, fmt::format("expected an integer in {} {}, found '{}'", kw.text, entry + 1, shown(t.text)));
    return i;
  }

  [[noreturn]] void out_of_range(std::size_t line, long long index, std::string_view section, std::size_t entry) {
    const std::size_t np = mesh_.points.size();
    if (np == 0)
      fail_at(line,
              fmt::format("vertex index {} in {} {} is out of range: the file has no vertices", index, section, entry));
    fail_at(line, fmt::format("vertex index {} in {} {} is out of range 1..{}", index, section, entry, np));
  }

  void read_vertices(const Token& kw) {
    once(kw, have_vertices_);
    const std::size_t n = count(kw, "the number of vertices");
    if (n > std::numeric_limits<std::uint32_t>::max() - 1)
      fail_at(kw.line, fmt::format("Vertices: {} vertices is more than this tool supports", n));
    mesh_.points.reserve(std::min(n, max_tokens(sc_.size()) / 4));
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 p;
      for (int c = 0; c < 3; ++c) {
        const Token t = value(kw, n, i);
        if (!parse_real(t.text, p[c]))
          fail_at(t.line, fmt::format("expected a number in Vertices {}, found '{}'", i + 1, shown(t.text)));
      }
      integer(kw, value(kw, n, i), i);  // the reference: checked, not kept
      mesh_.points.push_back(p);
    }
  }

  // K vertex indices and a reference per entry.
  template <std::size_t K>
  void read_elements(const Token& kw, std::vector<std::array<std::uint32_t, K>>& out, std::vector<int>* refs) {
    const std::size_t n = count(kw, "the number of entries");
    out.reserve(std::min(n, max_tokens(sc_.size()) / (K + 1)));
    if (refs) refs->reserve(out.capacity());
    for (std::size_t i = 0; i < n; ++i) {
      std::array<std::uint32_t, K> e;
      for (std::size_t c = 0; c < K; ++c) {
        const Token t = value(kw, n, i);
        const long long v = integer(kw, t, i);
        if (v < 1) {
          if (have_vertices_) out_of_range(t.line, v, kw.text, i + 1);
          fail_at(t.line,
                  fmt::format("vertex index {} in {} {} is out of range: indices start at 1", v, kw.text, i + 1));
        }
        if (have_vertices_) {
          if (v > static_cast<long long>(mesh_.points.size())) out_of_range(t.line, v, kw.text, i + 1);
        } else if (v > std::numeric_limits<std::uint32_t>::max()) {
          out_of_range(t.line, v, kw.text, i + 1);
        } else if (v > pending_.index) {
          pending_ = {v, t.line, i + 1, kw.text};
        }
        e[c] = static_cast<std::uint32_t>(v - 1);
      }
      const Token r = value(kw, n, i);
      const long long ref = integer(kw, r, i);
      if (refs) {
        if (ref < std::numeric_limits<int>::min() || ref > std::numeric_limits<int>::max())
          fail_at(r.line, fmt::format("reference {} in {} {} does not fit an int", ref, kw.text, i + 1));
        refs->push_back(static_cast<int>(ref));
      }
      out.push_back(e);
    }
  }

  void skip_section(const Token& kw, std::size_t per_entry) {
    const std::size_t n = count(kw, "the number of entries");
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < per_entry; ++c) {
        const Token t = value(kw, n, i);
        double d = 0;
        if (!parse_real(t.text, d))
          fail_at(t.line, fmt::format("expected a number in {} {}, found '{}'", kw.text, i + 1, shown(t.text)));
      }
    }
  }

  TextScanner sc_;
  RawTetMesh mesh_;
  bool have_vertices_ = false, have_tets_ = false, have_triangles_ = false;
  Pending pending_;  // the largest index read before Vertices
};

}  // namespace

Expected<RawTetMesh> read_medit(const std::filesystem::path& path) { return parse_text_file<MeditParser>(path); }

Expected<RawTetMesh> parse_medit_text(std::string_view text, const std::string& name) {
  return parse_text<MeditParser>(text, name);
}

}  // namespace dualblock
