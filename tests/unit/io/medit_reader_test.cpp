#include "dualblock/io/medit_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/temp_dir.h"

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace dualblock {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using dualblock::testing::TempDir;

// A small valid file; the line numbers are relied upon by the bad-input cases.
const std::vector<std::string> kTinyLines = {
    "MeshVersionFormatted 2",  // 1
    "Dimension 3",             // 2
    "Vertices",                // 3
    "5",                       // 4
    "0 0 0 1",                 // 5
    "1 0 0 1",                 // 6
    "0 1 0 1",                 // 7
    "0 0 1 1",                 // 8
    "1 1 1 2",                 // 9
    "Edges",                   // 10
    "1",                       // 11
    "1 2 7",                   // 12
    "Triangles",               // 13
    "2",                       // 14
    "1 2 3 10",                // 15
    "2 5 3 11",                // 16
    "Tetrahedra",              // 17
    "2",                       // 18
    "3 2 4 1 1",               // 19
    "2 3 4 5 2",               // 20
    "Corners",                 // 21
    "1",                       // 22
    "1",                       // 23
    "End",                     // 24
};

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

std::string tiny_with(int line, const std::string& text) {
  auto lines = kTinyLines;
  lines.at(line - 1) = text;
  return join(lines);
}

std::string tiny_cut(int keep, const std::string& partial = "") {
  std::vector<std::string> lines(kTinyLines.begin(), kTinyLines.begin() + keep);
  return join(lines) + partial;
}

using Tet = std::array<std::uint32_t, 4>;
using Tri = std::array<std::uint32_t, 3>;

TEST(MeditReader, ReadsGmshFile) {
  const auto r = read_medit(DUALBLOCK_TEST_DATA_DIR "/io/gmsh_mixed.mesh");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RawTetMesh& m = *r;
  ASSERT_EQ(m.points.size(), 5u);
  EXPECT_EQ(m.points[4], (Vec3{1, 1, 1}));
  ASSERT_EQ(m.tets.size(), 2u);
  EXPECT_EQ(m.tets[0], (Tet{2, 1, 3, 0}));  // "3 2 4 1" in the file
  EXPECT_EQ(m.tets[1], (Tet{1, 2, 3, 4}));
  ASSERT_EQ(m.triangles.size(), 7u);
  EXPECT_EQ(m.triangles[0], (Tri{0, 1, 2}));
  EXPECT_EQ(m.triangle_refs, (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(m.ignored_cells, 0u);
  EXPECT_FALSE(m.colors.has_value());
  EXPECT_FALSE(m.frame_axes.has_value());
  EXPECT_FALSE(m.sing_tet.has_value());
}

TEST(MeditReader, ReadsTinyFile) {
  TempDir dir;
  const auto r = read_medit(dir.write("tiny.mesh", join(kTinyLines)));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->points.size(), 5u);
  EXPECT_EQ(r->tets.size(), 2u);
  EXPECT_EQ(r->triangles, (std::vector<Tri>{{0, 1, 2}, {1, 4, 2}}));
  EXPECT_EQ(r->triangle_refs, (std::vector<int>{10, 11}));
}

TEST(MeditReader, SkipsCommentsAndOtherSectionsInAnyOrder) {
  TempDir dir;
  const std::string text =
      "# written by hand\r\n"
      "meshversionformatted 1\r\n"
      "Dimension\r\n3\r\n"
      "Tetrahedra 1\r\n"
      "1 2 3 4 0   # before Vertices: checked at the end\r\n"
      "RequiredVertices 2 1 2\r\n"
      "Ridges 1 1\r\n"
      "Normals 1 0 0 1\r\n"
      "NormalAtVertices 1 1 1\r\n"
      "Quadrilaterals 1 1 2 3 4 0\r\n"
      "Vertices 4\r\n"
      "0 0 0 1 1 0 0 1\r\n"
      "0 1 0 1 0 0 nan 1\r\n";  // no End
  const auto r = read_medit(dir.write("hand.mesh", text));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->points.size(), 4u);
  EXPECT_TRUE(std::isnan(r->points[3][2]));  // NaN is left to validation
  EXPECT_EQ(r->tets, (std::vector<Tet>{{0, 1, 2, 3}}));
  EXPECT_TRUE(r->triangles.empty());
}

TEST(MeditReader, MissingFileCannotOpen) {
  TempDir dir;
  const auto r = read_medit(dir.path() / "absent.mesh");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::input);
  EXPECT_THAT(r.error().message, HasSubstr("absent.mesh"));
  EXPECT_THAT(r.error().message, HasSubstr("cannot open"));
}

TEST(MeditReader, DirectoryCannotOpen) {
  TempDir dir;
  fs::create_directory(dir.path() / "folder.mesh");
  const auto r = read_medit(dir.path() / "folder.mesh");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::input);
  EXPECT_THAT(r.error().message, HasSubstr("folder.mesh"));
  EXPECT_THAT(r.error().message, HasSubstr("cannot open"));
}

struct BadCase {
  std::string name;
  std::string text;
  int line;          // expected "bad.mesh:LINE:"
  std::string what;  // expected in the message
};

std::ostream& operator<<(std::ostream& os, const BadCase& c) { return os << c.name; }

class MeditBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(MeditBadInput, GivesLocatedInputError) {
  const BadCase& c = GetParam();
  TempDir dir;
  const auto r = read_medit(dir.write("bad.mesh", c.text));
  ASSERT_FALSE(r.ok()) << "accepted: " << c.name;
  EXPECT_EQ(r.error().kind, ErrorKind::input);
  EXPECT_THAT(r.error().message, HasSubstr("bad.mesh:" + std::to_string(c.line) + ": "));
  EXPECT_THAT(r.error().message, HasSubstr(c.what));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MeditBadInput,
    ::testing::Values(
        BadCase{"Empty", "", 1, "empty"}, BadCase{"OnlyComments", "# nothing\n\n", 1, "empty"},
        BadCase{"WrongFirstKeyword", tiny_with(1, "MeshVersion 2"), 1,
                "expected keyword 'MeshVersionFormatted', found 'MeshVersion'"},
        BadCase{"BadVersion", tiny_with(1, "MeshVersionFormatted two"), 1, "expected the format version, found 'two'"},
        BadCase{"Dimension2", tiny_with(2, "Dimension 2"), 2, "only Dimension 3 is supported, found 2"},
        BadCase{"UnknownKeyword", tiny_with(10, "Edgez"), 10, "unknown section keyword 'Edgez'"},
        BadCase{"EndsAfterKeyword", tiny_cut(3), 3, "Vertices: expected the number of vertices, the file ends"},
        BadCase{"NegativeCount", tiny_with(4, "-5"), 4, "negative count -5"},
        BadCase{"TruncatedVertices", tiny_cut(6, "0 1 0"), 3, "expected 5 entries in Vertices, the file ends after 2"},
        BadCase{"TruncatedEdges", tiny_cut(11, "1"), 10, "expected 1 entries in Edges, the file ends after 0"},
        BadCase{"TruncatedTriangles", tiny_cut(15), 13, "expected 2 entries in Triangles, the file ends after 1"},
        BadCase{"TruncatedTetrahedra", tiny_cut(19, "2 3"), 17,
                "expected 2 entries in Tetrahedra, the file ends after 1"},
        BadCase{"TruncatedCorners", tiny_cut(22), 21, "expected 1 entries in Corners, the file ends after 0"},
        BadCase{"CountTooLarge", tiny_with(18, "3"), 21, "expected an integer in Tetrahedra 3, found 'Corners'"},
        BadCase{"NonNumericCoordinate", tiny_with(7, "0 one 0 1"), 7, "expected a number in Vertices 3, found 'one'"},
        BadCase{"NonIntegerIndex", tiny_with(20, "2 3 4.5 5 2"), 20,
                "expected an integer in Tetrahedra 2, found '4.5'"},
        BadCase{"NonIntegerRef", tiny_with(9, "1 1 1 x"), 9, "expected an integer in Vertices 5, found 'x'"},
        BadCase{"ZeroIndex", tiny_with(20, "2 3 0 5 2"), 20, "vertex index 0 in Tetrahedra 2 is out of range 1..5"},
        BadCase{"NegativeIndex", tiny_with(15, "1 -2 3 10"), 15, "vertex index -2 in Triangles 1 is out of range 1..5"},
        BadCase{"OutOfRangeIndex", tiny_with(19, "3 2 4 6 1"), 19,
                "vertex index 6 in Tetrahedra 1 is out of range 1..5"},
        BadCase{"OutOfRangeBeforeVertices",
                "MeshVersionFormatted 2\nDimension 3\nTetrahedra\n1\n1 2 3 9 0\nVertices\n1\n0 0 0 0\nEnd\n", 5,
                "vertex index 9 in Tetrahedra 1 is out of range 1..1"},
        BadCase{"NoVertices", "MeshVersionFormatted 2\nTriangles 1\n1 2 3 0\nEnd\n", 3,
                "vertex index 3 in Triangles 1 is out of range: the file has no vertices"},
        BadCase{"SecondVertices", tiny_cut(9) + "Vertices 0\n", 10, "a second Vertices section"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return info.param.name; });

}  // namespace
}  // namespace dualblock
