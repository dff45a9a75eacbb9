// Dual zones and validity rules on a cube cut by planar sheets (built directly, not traced).
#include <gtest/gtest.h>

#include <algorithm>

#include <fmt/format.h>

#include "dualblock/dual/dual_structure.h"
#include "dualblock/dual/validity.h"
#include "dualblock/geometry/feature_detection.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "support/fixtures.h"
#include "support/plane_sheets.h"

using namespace dualblock;
using namespace dualblock::testing;

namespace {

bool has_rule(const ValidityReport& report, int rule) {
  return std::any_of(report.violations.begin(), report.violations.end(), [&](const Violation& v) { return v.rule == rule; });
}

TEST(DualStructure, ThreeSheetsMakeEightCornerZonesAndOneNode) {
  const Cube cube = make_cube(8);
  Planes planes;
  planes.sheets.push_back(plane_sheet(cube.mesh, {0.47, 0, 0}, {1, 0, 0}));
  planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0.53, 0}, {0, 1, 0}));
  planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0, 0.51}, {0, 0, 1}));
  const auto refs = planes.refs();
  const DualStructure dual = build_dual_structure(cube.mesh, cube.geometry, cube.singularities, refs);
  ASSERT_EQ(dual.zones.size(), 8u);
  ASSERT_EQ(dual.nodes.size(), 1u);
  EXPECT_EQ(dual.nodes[0].label[0].sheet, 1u);
  EXPECT_EQ(dual.nodes[0].label[1].sheet, 2u);
  EXPECT_EQ(dual.nodes[0].label[2].sheet, 3u);
  std::vector<GeomVertexId> corners;
  for (const DualZone& zone : dual.zones) {
    EXPECT_EQ(zone.dim, 0);
    ASSERT_EQ(zone.corners.size(), 1u);
    corners.push_back(zone.corners[0]);
    EXPECT_EQ(zone.bounding_sheets, (std::vector<std::uint32_t>{1, 2, 3}));
    EXPECT_EQ(zone.sharp_curves.size(), 3u);
  }
  std::sort(corners.begin(), corners.end());
  EXPECT_EQ(std::unique(corners.begin(), corners.end()), corners.end());  // each corner in its own zone
  // Every tet is in exactly one zone or in a sheet.
  for (std::uint32_t t = 0; t < cube.mesh.num_tets(); ++t)
    EXPECT_EQ(!dual.tet_zone[t].valid(), dual.pieces_in(TetId(t)) > 0) << t;
  const ValidityReport report = check_validity(cube.mesh, cube.geometry, cube.singularities, refs, dual);
  EXPECT_TRUE(report.valid) << (report.violations.empty() ? "" : report.violations[0].message);
}

TEST(DualStructure, SixSheetsMake27ZonesAndEightNodes) {
  const Cube cube = make_cube(10);
  Planes planes;
  for (double x : {0.33, 0.67}) planes.sheets.push_back(plane_sheet(cube.mesh, {x, 0, 0}, {1, 0, 0}));
  for (double y : {0.31, 0.69}) planes.sheets.push_back(plane_sheet(cube.mesh, {0, y, 0}, {0, 1, 0}));
  for (double z : {0.29, 0.71}) planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0, z}, {0, 0, 1}));
  const auto refs = planes.refs();
  const DualStructure dual = build_dual_structure(cube.mesh, cube.geometry, cube.singularities, refs);
  EXPECT_EQ(dual.zones.size(), 27u);
  EXPECT_EQ(dual.nodes.size(), 8u);
  std::size_t interior = 0, on_face = 0, on_curve = 0, on_vertex = 0;
  for (const DualZone& zone : dual.zones) {
    interior += zone.dim == 3;
    on_face += zone.dim == 2;
    on_curve += zone.dim == 1;
    on_vertex += zone.dim == 0;
  }
  EXPECT_EQ(interior, 1u);
  EXPECT_EQ(on_face, 6u);
  EXPECT_EQ(on_curve, 12u);
  EXPECT_EQ(on_vertex, 8u);
  EXPECT_TRUE(check_validity(cube.mesh, cube.geometry, cube.singularities, refs, dual).valid);
}

TEST(Validity, TwoSheetsBreakRuleOne) {
  const Cube cube = make_cube(6);
  Planes planes;
  planes.sheets.push_back(plane_sheet(cube.mesh, {0.47, 0, 0}, {1, 0, 0}));
  planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0.53, 0}, {0, 1, 0}));
  const auto refs = planes.refs();
  const DualStructure dual = build_dual_structure(cube.mesh, cube.geometry, cube.singularities, refs);
  EXPECT_EQ(dual.zones.size(), 4u);
  const ValidityReport report = check_validity(cube.mesh, cube.geometry, cube.singularities, refs, dual);
  EXPECT_FALSE(report.valid);
  ASSERT_TRUE(has_rule(report, 1));
  // Along two axes only, each zone holds two corners: rule 2 names both vertex ids.
  std::size_t rule2 = 0;
  for (const Violation& v : report.violations) {
    if (v.rule != 2) continue;
    ++rule2;
    ASSERT_EQ(v.zones.size(), 1u);
    const DualZone& zone = dual.zones[v.zones[0]];
    ASSERT_EQ(zone.corners.size(), 2u);
    EXPECT_NE(v.message.find(fmt::format("geometric vertices {} and {}", zone.corners[0].value, zone.corners[1].value)),
              std::string::npos)
        << v.message;
    EXPECT_EQ(v.entities.size(), 2u);
    // The location is the centroid of one of the zone's tets.
    EXPECT_TRUE(std::any_of(zone.tets.begin(), zone.tets.end(),
                            [&](TetId t) { return norm(cube.mesh.tet_centroid(t) - v.at) < 1e-12; }));
  }
  EXPECT_EQ(rule2, 4u);
}

TEST(Validity, ZoneCrossedByTwoLinesBreaksRuleFive) {
  Cube cube = make_cube(10);
  Planes planes;
  for (double x : {0.23, 0.77}) planes.sheets.push_back(plane_sheet(cube.mesh, {x, 0, 0}, {1, 0, 0}));
  for (double y : {0.21, 0.79}) planes.sheets.push_back(plane_sheet(cube.mesh, {0, y, 0}, {0, 1, 0}));
  for (double z : {0.19, 0.81}) planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0, z}, {0, 0, 1}));
  // Two fake vertical singular lines through the central zone.
  for (std::uint32_t line = 0; line < 2; ++line) {
    SingularLine l;
    l.valence = 3;
    const double x = line == 0 ? 0.42 : 0.58;
    for (std::uint32_t t = 0; t < cube.mesh.num_tets(); ++t) {
      const Vec3 c = cube.mesh.tet_centroid(TetId(t));
      if (std::abs(c[0] - x) < 0.05 && std::abs(c[1] - 0.5) < 0.05 && cube.singularities.tet_line[t] == UINT32_MAX) {
        cube.singularities.tet_line[t] = line;
        cube.singularities.tet_class[t] = TetSingularity::line;
        l.tets.push_back(TetId(t));
      }
    }
    cube.singularities.lines.push_back(l);
  }
  const auto refs = planes.refs();
  const DualStructure dual = build_dual_structure(cube.mesh, cube.geometry, cube.singularities, refs);
  const ValidityReport report = check_validity(cube.mesh, cube.geometry, cube.singularities, refs, dual);
  std::size_t rule5 = 0;
  for (const Violation& v : report.violations)
    if (v.rule == 5) {
      ++rule5;
      EXPECT_NE(v.message.find("singular lines 0 and 1"), std::string::npos) << v.message;
      ASSERT_EQ(v.entities.size(), 2u);
      EXPECT_EQ(v.entities[0].kind, "singular_line");
      EXPECT_EQ(dual.zones[v.zones[0]].dim, 3);
    }
  EXPECT_EQ(rule5, 1u);
}

TEST(Validity, SheetsWithNoVertexBetweenThemBreakRuleSeven) {
  const Cube cube = make_cube(6);
  Planes planes;
  // Two planes between the vertex layers x = 1/3 and x = 1/2: no vertex between them.
  planes.sheets.push_back(plane_sheet(cube.mesh, {0.40, 0, 0}, {1, 0, 0}));
  planes.sheets.push_back(plane_sheet(cube.mesh, {0.41, 0, 0}, {1, 0, 0}));
  planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0.53, 0}, {0, 1, 0}));
  planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0, 0.51}, {0, 0, 1}));
  const auto refs = planes.refs();
  const DualStructure dual = build_dual_structure(cube.mesh, cube.geometry, cube.singularities, refs);
  EXPECT_EQ(dual.zones.size(), 8u);  // the layer between the two planes has no vertex: no zone
  const ValidityReport report = check_validity(cube.mesh, cube.geometry, cube.singularities, refs, dual);
  std::size_t found = 0;
  for (const Violation& v : report.violations)
    if (v.rule == 7) {
      ++found;
      ASSERT_EQ(v.entities.size(), 2u);
      EXPECT_EQ(v.entities[0].id, 1u);
      EXPECT_EQ(v.entities[1].id, 2u);
      EXPECT_NE(v.message.find("sheets 1 and 2 run within one mesh edge of each other"), std::string::npos) << v.message;
    }
  EXPECT_EQ(found, 1u);
}

TEST(DualStructure, LayerOneTetThickIsAZoneOfVertices) {
  const Cube cube = make_cube(6);
  Planes planes;
  // A plane so close to x = 0 that every tet of the first layer is crossed: the face's vertices
  // are still a region of the part, split in four by the other two planes.
  planes.sheets.push_back(plane_sheet(cube.mesh, {0.01, 0, 0}, {1, 0, 0}));
  planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0.53, 0}, {0, 1, 0}));
  planes.sheets.push_back(plane_sheet(cube.mesh, {0, 0, 0.51}, {0, 0, 1}));
  const auto refs = planes.refs();
  const DualStructure dual = build_dual_structure(cube.mesh, cube.geometry, cube.singularities, refs);
  ASSERT_EQ(dual.zones.size(), 8u);
  std::size_t tetless = 0;
  for (const DualZone& zone : dual.zones) {
    if (!zone.tets.empty()) continue;
    ++tetless;
    EXPECT_EQ(zone.bounding_sheets, (std::vector<std::uint32_t>{1, 2, 3}));
    for (VertexId v : zone.vertices) EXPECT_EQ(cube.mesh.point(v)[0], 0.0);
  }
  EXPECT_EQ(tetless, 4u);
  // The 4 x 4 vertices of the face x = 0 with y, z < 0.5 (y < 0.53, z < 0.51): 3 x 3 + ... per quadrant.
  std::size_t face_vertices = 0;
  for (std::uint32_t z = 4; z < 8; ++z) face_vertices += dual.zones[z].vertices.size();
  EXPECT_EQ(face_vertices, 49u);
  const ValidityReport report = check_validity(cube.mesh, cube.geometry, cube.singularities, refs, dual);
  EXPECT_TRUE(report.valid) << (report.violations.empty() ? "" : report.violations.front().message);
}

// One rule on its own, on a structure written by hand: no mesh, no sheets.
TEST(Validity, RuleFourAloneCountsInteriorPointsOnly) {
  SingularityGraph singularities;
  singularities.lines.resize(1);
  singularities.lines[0].mixed_3_5 = true;
  singularities.points.resize(3);
  singularities.points[2].boundary = true;
  singularities.points[1].lines = {0};  // reached only by a 3-5 line
  DualStructure dual;
  dual.zones.resize(2);
  dual.zones[0].dim = 3;
  dual.zones[0].points = {0, 1};
  dual.zones[1].dim = 2;  // a boundary zone: rule 2's, not rule 4's
  dual.zones[1].points = {0, 1, 2};

  const std::vector<Violation> found = check_rule_4(singularities, dual);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].rule, 4);
  EXPECT_EQ(found[0].zones, std::vector<std::uint32_t>{0});
  ASSERT_EQ(found[0].entities.size(), 2u);
  EXPECT_EQ(found[0].entities[1].kind, "singular_point");
  EXPECT_EQ(found[0].entities[1].id, 1u);
  EXPECT_EQ(found[0].message, "zone 0 contains singular points 0 and 1: add a sheet between them");

  ValidityOptions relaxed;
  relaxed.relax_3_5_lines = true;
  EXPECT_TRUE(check_rule_4(singularities, dual, relaxed).empty());
}

}  // namespace
