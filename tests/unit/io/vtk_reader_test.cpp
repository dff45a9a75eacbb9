#include "dualblock/io/vtk_reader.h"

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

// A small valid file: 5 points, two tets and a line, colors, a frame field, sing_tet.
// The line numbers below are relied upon by the bad-input cases.
const std::vector<std::string> kTinyLines = {
    "# vtk DataFile Version 3.0",      // 1
    "tiny",                            // 2
    "ASCII",                           // 3
    "DATASET UNSTRUCTURED_GRID",       // 4
    "POINTS 5 float",                  // 5
    "0 0 0 1 0 0",                     // 6
    "0 1 0 0 0 1",                     // 7
    "1 1 1",                           // 8
    "CELLS 3 13",                      // 9
    "4 0 1 2 3",                       // 10
    "4 1 2 3 4",                       // 11
    "2 0 4",                           // 12
    "CELL_TYPES 3",                    // 13
    "10 10 3",                         // 14
    "POINT_DATA 5",                    // 15
    "SCALARS BND_VERTEX_COLOR int 1",  // 16
    "LOOKUP_TABLE default",            // 17
    "1 2 0 0 3",                       // 18
    "VECTORS FF_X_POS float",          // 19
    "1 0 0 1 0 0 1 0 0 1 0 0 1 0 0",   // 20
    "VECTORS FF_Y_POS float",          // 21
    "0 1 0 0 1 0 0 1 0 0 1 0 0 1 0",   // 22
    "VECTORS FF_Z_POS float",          // 23
    "0 0 1 0 0 1 0 0 1 0 0 1 0 0 1",   // 24
    "CELL_DATA 3",                     // 25
    "SCALARS sing_tet int",            // 26
    "LOOKUP_TABLE default",            // 27
    "0 1 1",                           // 28
};

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// The tiny file with line `line` (1-based) replaced.
std::string tiny_with(int line, const std::string& text) {
  auto lines = kTinyLines;
  lines.at(line - 1) = text;
  return join(lines);
}

// The tiny file cut after `keep` whole lines, plus an optional partial line.
std::string tiny_cut(int keep, const std::string& partial = "") {
  std::vector<std::string> lines(kTinyLines.begin(), kTinyLines.begin() + keep);
  return join(lines) + partial;
}

std::size_t count_nonzero(const std::vector<int>& v) {
  std::size_t n = 0;
  for (int x : v) n += x != 0;
  return n;
}

TEST(VtkReader, ReadsGmdsSample) {
  const auto r = read_vtk(DUALBLOCK_SHARED_DIR "/models/gmds/simpleCubeV2_FF.vtk");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RawTetMesh& m = *r;
  EXPECT_EQ(m.points.size(), 249u);
  EXPECT_EQ(m.tets.size(), 789u);
  EXPECT_EQ(m.ignored_cells, 0u);
  EXPECT_TRUE(m.triangles.empty());
  EXPECT_EQ(m.points[0], (Vec3{0, 0, 1}));
  EXPECT_EQ(m.tets[0], (std::array<std::uint32_t, 4>{205, 77, 192, 218}));

  ASSERT_TRUE(m.colors.has_value());
  ASSERT_EQ(m.colors->vertex.size(), 249u);
  ASSERT_EQ(m.colors->curve.size(), 249u);
  ASSERT_EQ(m.colors->surface.size(), 249u);
  EXPECT_EQ(count_nonzero(m.colors->vertex), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(m.colors->vertex[i], i + 1);
  EXPECT_EQ(m.colors->curve[8], 10);  // the file's curve colours, not the surface ones
  EXPECT_EQ(m.colors->surface[56], 4);

  ASSERT_TRUE(m.frame_axes.has_value());
  ASSERT_EQ(m.frame_axes->size(), 249u);
  EXPECT_NEAR((*m.frame_axes)[0][0][1], 1.0, 1e-12);   // FF_X_POS of point 0: (-2.2e-16, 1, 0)
  EXPECT_NEAR((*m.frame_axes)[0][1][0], -1.0, 1e-12);  // FF_Y_POS: (-1, -2.2e-16, 0)
  EXPECT_NEAR((*m.frame_axes)[0][2][2], 1.0, 1e-12);   // FF_Z_POS: (0, 0, 1)

  ASSERT_TRUE(m.sing_tet.has_value());
  EXPECT_EQ(m.sing_tet->size(), 789u);
}

TEST(VtkReader, ReadsGmshMixedCells) {
  const auto r = read_vtk(DUALBLOCK_TEST_DATA_DIR "/io/gmsh_mixed.vtk");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RawTetMesh& m = *r;
  ASSERT_EQ(m.points.size(), 5u);
  EXPECT_EQ(m.points[4], (Vec3{1, 1, 1}));
  ASSERT_EQ(m.tets.size(), 2u);
  EXPECT_EQ(m.tets[0], (std::array<std::uint32_t, 4>{2, 1, 3, 0}));
  EXPECT_EQ(m.tets[1], (std::array<std::uint32_t, 4>{1, 2, 3, 4}));
  EXPECT_EQ(m.ignored_cells, 21u);  // 5 vertices, 9 lines, 7 triangles
  EXPECT_FALSE(m.colors.has_value());
  EXPECT_FALSE(m.frame_axes.has_value());
  EXPECT_FALSE(m.sing_tet.has_value());
}

TEST(VtkReader, ReadsTinyFileAndKeepsSingTetOfTetsOnly) {
  TempDir dir;
  const auto r = read_vtk(dir.write("tiny.vtk", join(kTinyLines)));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->points.size(), 5u);
  EXPECT_EQ(r->tets.size(), 2u);
  EXPECT_EQ(r->ignored_cells, 1u);
  ASSERT_TRUE(r->colors.has_value());
  EXPECT_EQ(r->colors->vertex, (std::vector<int>{1, 2, 0, 0, 3}));
  EXPECT_EQ(r->colors->curve, (std::vector<int>(5, 0)));  // missing: filled with 0
  EXPECT_EQ(r->colors->surface, (std::vector<int>(5, 0)));
  ASSERT_TRUE(r->frame_axes.has_value());
  EXPECT_EQ((*r->frame_axes)[3][1], (Vec3{0, 1, 0}));
  ASSERT_TRUE(r->sing_tet.has_value());
  EXPECT_EQ(*r->sing_tet, (std::vector<int>{0, 1}));
}

TEST(VtkReader, SkipsOtherArraysFieldsAndQuadraticTets) {
  TempDir dir;
  const std::string text =
      "# vtk DataFile Version 4.2\r\n"
      "\r\n"  // empty title
      "ascii\r\n"
      "DATASET UNSTRUCTURED_GRID\r\n"
      "FIELD FieldData 2\r\n"
      "TIME 1 1 double\r\n"
      "0.5\r\n"
      "Names 1 1 string\r\n"
      "hello\r\n"
      "POINTS 4 double\r\n"
      "0 0 0 1 0\r\n"
      "0 0 1 0 0 0 nan\r\n"
      "CELLS 3 20\r\n"
      "4 0 1 2 3\r\n"
      "10 0 1 2 3 0 1 2 3 0 1\r\n"
      "3 0 1 2\r\n"
      "CELL_TYPES 3\r\n"
      "10\r\n24\r\n5\r\n"
      "CELL_DATA 3\r\n"
      "FIELD FieldData 2\r\n"
      "sing_tet 1 3 int\r\n"
      "7 8 9\r\n"
      "Other 2 3 float\r\n"
      "1 2 3 4 5 6\r\n"
      "POINT_DATA 4\r\n"
      "SCALARS GMDS_ID int 1\r\n"
      "LOOKUP_TABLE default\r\n"
      "0 1 2 3\r\n"
      "SCALARS BND_SURFACE_COLOR float\r\n"
      "LOOKUP_TABLE default\r\n"
      "0 2.0 0 5\r\n"
      "SCALARS rgba float 4\r\n"
      "LOOKUP_TABLE my_table\r\n"
      "0 0 0 0 1 1 1 1 0 0 0 0 1 1 1 1\r\n"
      "LOOKUP_TABLE my_table 2\r\n"
      "0 0 0 1 1 1 1 1\r\n"
      "NORMALS n float\r\n"
      "1 0 0 1 0 0 1 0 0 1 0 0\r\n"
      "METADATA\r\n"
      "INFORMATION 1\r\n"
      "NAME L2_NORM_RANGE LOCATION vtkDataArray\r\n"
      "DATA 2 1 1\r\n"
      "\r\n"
      "VECTORS quaternion_rep_X float\r\n"
      "1 0 0 1 0 0 1 0 0 1 0 0\r\n"
      "VECTORS quaternion_rep_Y float\r\n"
      "0 1 0 0 1 0 0 1 0 0 1 0\r\n"
      "VECTORS quaternion_rep_Z float\r\n"
      "0 0 1 0 0 1 0 0 1 0 0 1\r\n"
      "VECTORS FF_X_POS float\r\n"  // an incomplete FF set is ignored when the quaternion set is complete
      "1 0 0 1 0 0 1 0 0 1 0 0\r\n";
  const auto r = read_vtk(dir.write("extras.vtk", text));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->points.size(), 4u);
  EXPECT_TRUE(std::isnan(r->points[3][2]));  // NaN is left to validation
  EXPECT_EQ(r->tets.size(), 1u);
  EXPECT_EQ(r->ignored_cells, 2u);
  ASSERT_TRUE(r->sing_tet.has_value());
  EXPECT_EQ(*r->sing_tet, (std::vector<int>{7}));
  ASSERT_TRUE(r->colors.has_value());
  EXPECT_EQ(r->colors->surface, (std::vector<int>{0, 2, 0, 5}));
  EXPECT_EQ(r->colors->vertex, (std::vector<int>(4, 0)));
  ASSERT_TRUE(r->frame_axes.has_value());
  EXPECT_EQ((*r->frame_axes)[2][2], (Vec3{0, 0, 1}));
}

TEST(VtkReader, ReadsVtk5OffsetsAndConnectivity) {
  TempDir dir;
  const std::string text =
      "# vtk DataFile Version 5.1\n"
      "vtk output\n"
      "ASCII\n"
      "DATASET UNSTRUCTURED_GRID\n"
      "POINTS 5 float\n"
      "0 0 0 1 0 0 0 1 0 0 0 1 1 1 1\n"
      "CELLS 3 7\n"
      "OFFSETS vtktypeint64\n"
      "0 4 7\n"
      "CONNECTIVITY vtktypeint64\n"
      "0 1 2 3 1 2 4\n"
      "CELL_TYPES 2\n"
      "10\n"
      "5\n";
  const auto r = read_vtk(dir.write("v5.vtk", text));
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->tets.size(), 1u);
  EXPECT_EQ(r->tets[0], (std::array<std::uint32_t, 4>{0, 1, 2, 3}));
  EXPECT_EQ(r->ignored_cells, 1u);
}

TEST(VtkReader, MissingFileCannotOpen) {
  TempDir dir;
  const auto r = read_vtk(dir.path() / "absent.vtk");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::input);
  EXPECT_THAT(r.error().message, HasSubstr("absent.vtk"));
  EXPECT_THAT(r.error().message, HasSubstr("cannot open"));
}

TEST(VtkReader, DirectoryCannotOpen) {
  TempDir dir;
  fs::create_directory(dir.path() / "folder.vtk");
  const auto r = read_vtk(dir.path() / "folder.vtk");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::input);
  EXPECT_THAT(r.error().message, HasSubstr("folder.vtk"));
  EXPECT_THAT(r.error().message, HasSubstr("cannot open"));
  EXPECT_THAT(r.error().message, HasSubstr("directory"));
}

struct BadCase {
  std::string name;
  std::string text;
  int line;          // expected "bad.vtk:LINE:"
  std::string what;  // expected in the message
};

std::ostream& operator<<(std::ostream& os, const BadCase& c) { return os << c.name; }

class VtkBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(VtkBadInput, GivesLocatedInputError) {
  const BadCase& c = GetParam();
  TempDir dir;
  const auto r = read_vtk(dir.write("bad.vtk", c.text));
  ASSERT_FALSE(r.ok()) << "accepted: " << c.name;
  EXPECT_EQ(r.error().kind, ErrorKind::input);
  EXPECT_THAT(r.error().message, HasSubstr("bad.vtk:" + std::to_string(c.line) + ": "));
  EXPECT_THAT(r.error().message, HasSubstr(c.what));
}

const std::string kBinaryHeader =
    "# vtk DataFile Version 3.0\ntitle\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n\x3f\x80\x00\x00";

INSTANTIATE_TEST_SUITE_P(
    Cases, VtkBadInput,
    ::testing::Values(
        BadCase{"Empty", "", 1, "empty"}, BadCase{"Blank", "\n\n", 1, "empty"},
        BadCase{"NotVtk", "hello\n", 1, "not a legacy VTK file"},
        BadCase{"Binary", kBinaryHeader, 3, "binary VTK is not supported"},
        BadCase{"WrongFormat", tiny_with(3, "ASCI"), 3, "expected keyword 'ASCII', found 'ASCI'"},
        BadCase{"NotUnstructured", tiny_with(4, "DATASET POLYDATA"), 4, "only DATASET UNSTRUCTURED_GRID"},
        BadCase{"WrongKeyword", tiny_with(5, "PONTS 5 float"), 5, "expected keyword 'POINTS', found 'PONTS'"},
        BadCase{"WrongCellsKeyword", tiny_with(9, "CELL 3 13"), 9, "expected keyword 'CELLS', found 'CELL'"},
        BadCase{"UnknownDataType", tiny_with(5, "POINTS 5 real"), 5, "unknown data type 'real'"},
        BadCase{"NegativePointCount", tiny_with(5, "POINTS -5 float"), 5, "negative count"},
        BadCase{"EndsAfterHeader", tiny_cut(4), 4, "ends before the POINTS section"},
        BadCase{"EndsInHeader", tiny_cut(2), 2, "expected 'ASCII' or 'BINARY'"},
        BadCase{"TruncatedPoints", tiny_cut(6, "0 1"), 5, "expected 5 points, the file ends after 2"},
        BadCase{"EndsBeforeCells", tiny_cut(8), 8, "ends before the CELLS section"},
        BadCase{"TruncatedCells", tiny_cut(10, "4 1 2"), 9, "expected 3 cells, the file ends after 1"},
        BadCase{"EndsBeforeCellTypes", tiny_cut(12), 12, "ends before the CELL_TYPES section"},
        BadCase{"TruncatedCellTypes", tiny_cut(13, "10"), 13, "expected 3 cell types, the file ends after 1"},
        BadCase{"TruncatedScalars", tiny_cut(17, "1 2"), 16,
                "SCALARS BND_VERTEX_COLOR: expected 5 values, the file ends after 2"},
        BadCase{"TruncatedVectors", tiny_cut(19, "1 0 0"), 19, "VECTORS FF_X_POS: expected 15 values"},
        BadCase{"TruncatedCellData", tiny_cut(27, "0"), 26, "SCALARS sing_tet: expected 3 values"},
        BadCase{"TruncatedField", tiny_cut(25) + "FIELD FieldData 2\nA 1 3 int\n1 2 3\n", 26,
                "FIELD FieldData: expected 2 arrays, the file ends after 1"},
        BadCase{"TruncatedFieldArray", tiny_cut(25) + "FIELD FieldData 1\nA 2 3 int\n1 2 3\n", 27,
                "A: expected 6 values, the file ends after 3"},
        BadCase{"NonNumericPoint", tiny_with(7, "0 1 x 0 0 1"), 7, "expected a number for point 2, found 'x'"},
        BadCase{"NegativeIndex", tiny_with(11, "4 1 2 -3 4"), 11, "cell 1: negative vertex index -3"},
        BadCase{"OutOfRangeIndex", tiny_with(11, "4 1 2 3 5"), 11, "cell 1: vertex index 5 is out of range 0..4"},
        BadCase{"NonIntegerIndex", tiny_with(10, "4 0 1 2 3.5"), 10, "expected a vertex index, found '3.5'"},
        BadCase{"CellsSizeMismatch", tiny_with(9, "CELLS 3 14"), 9, "CELLS size is 14 but the 3 cells hold 13"},
        BadCase{"CellTooLargeForSize", tiny_with(9, "CELLS 3 8"), 11, "more than the CELLS size 8"},
        BadCase{"CellTypesCountMismatch", tiny_with(13, "CELL_TYPES 2"), 13,
                "CELL_TYPES has 2 entries but CELLS (line 9) has 3 cells"},
        BadCase{"TetWithThreeVertices", tiny_with(14, "10 10 10"), 14, "cell 2 has type 10 (tetra) but 2 vertices"},
        BadCase{"NonNumericCellType", tiny_with(14, "10 ten 3"), 14, "cell 1: expected a cell type, found 'ten'"},
        BadCase{"PointDataCountMismatch", tiny_with(15, "POINT_DATA 4"), 15,
                "POINT_DATA has 4 values but the file has 5 points"},
        BadCase{"CellDataCountMismatch", tiny_with(25, "CELL_DATA 2"), 25,
                "CELL_DATA has 2 values but the file has 3 cells"},
        BadCase{"NonIntegerColor", tiny_with(18, "1 2 0 0.5 3"), 18, "expected an integer, found '0.5'"},
        BadCase{"NonNumericVector", tiny_with(22, "0 1 0 0 1 0 0 1 0 0 1 0 0 y 0"), 22, "expected a number, found 'y'"},
        BadCase{"MissingFrameAxis", tiny_with(21, "VECTORS FF_Y_NEG float"), 15, "FF_Y_POS is missing"},
        BadCase{"UnknownArrayKeyword", tiny_with(19, "VECTOR FF_X_POS float"), 19,
                "expected keyword 'SCALARS', 'VECTORS'"},
        // A skipped array one value short runs into the next keyword, which is not a number.
        BadCase{"ShortSkippedArray",
                tiny_cut(15) + "SCALARS GMDS_ID int 1\nLOOKUP_TABLE default\n0 1 2 3\n" +
                    "SCALARS X int 1\nLOOKUP_TABLE default\n0 0 0 0 0\n",
                19, "SCALARS GMDS_ID: expected a number, found 'SCALARS'"},
        BadCase{"SecondPoints", tiny_cut(14) + "POINTS 1 float\n0 0 0\n", 15, "a second POINTS section"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return info.param.name; });

}  // namespace
}  // namespace dualblock
