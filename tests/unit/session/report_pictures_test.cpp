#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dualblock/hex/hex_quality.h"
#include "dualblock/session/report_html.h"
#include "dualblock/session/report_pictures.h"

using namespace dualblock;

namespace {

std::size_t count(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + part.size())) ++n;
  return n;
}

// One block of n^3 hexes on a sheared unit cube; its 6 n^2 boundary quads outward.
HexMesh cube_block(std::uint32_t n) {
  HexMesh mesh;
  const std::uint32_t m = n + 1;
  const auto id = [m](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return i + m * (j + m * k); };
  for (std::uint32_t k = 0; k < m; ++k)
    for (std::uint32_t j = 0; j < m; ++j)
      for (std::uint32_t i = 0; i < m; ++i) {
        const double x = double(i) / n, y = double(j) / n, z = double(k) / n;
        mesh.points.push_back({x + 0.3 * y * z, y + 0.05 * std::sin(3 * x), z});
      }
  for (std::uint32_t k = 0; k < n; ++k)
    for (std::uint32_t j = 0; j < n; ++j)
      for (std::uint32_t i = 0; i < n; ++i)
        mesh.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                              id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  mesh.hex_block.assign(mesh.hexes.size(), 0);
  const auto hex = [n](std::uint32_t i, std::uint32_t j, std::uint32_t k) { return i + n * (j + n * k); };
  for (std::uint32_t a = 0; a < n; ++a)
    for (std::uint32_t b = 0; b < n; ++b) {
      mesh.boundary.push_back({{id(0, a, b), id(0, a, b + 1), id(0, a + 1, b + 1), id(0, a + 1, b)}, hex(0, a, b), SurfaceId(0)});
      mesh.boundary.push_back({{id(n, a, b), id(n, a + 1, b), id(n, a + 1, b + 1), id(n, a, b + 1)}, hex(n - 1, a, b), SurfaceId(1)});
      mesh.boundary.push_back({{id(a, 0, b), id(a + 1, 0, b), id(a + 1, 0, b + 1), id(a, 0, b + 1)}, hex(a, 0, b), SurfaceId(2)});
      mesh.boundary.push_back({{id(a, n, b), id(a, n, b + 1), id(a + 1, n, b + 1), id(a + 1, n, b)}, hex(a, n - 1, b), SurfaceId(3)});
      mesh.boundary.push_back({{id(a, b, 0), id(a, b + 1, 0), id(a + 1, b + 1, 0), id(a + 1, b, 0)}, hex(a, b, 0), SurfaceId(4)});
      mesh.boundary.push_back({{id(a, b, n), id(a + 1, b, n), id(a + 1, b + 1, n), id(a, b + 1, n)}, hex(a, b, n - 1), SurfaceId(5)});
    }
  return mesh;
}

std::vector<double> quality(const HexMesh& mesh) {
  std::vector<double> sj;
  for (const auto& h : mesh.hexes) {
    std::array<Vec3, 8> p;
    for (int k = 0; k < 8; ++k) p[k] = mesh.points[h[k]];
    sj.push_back(verdict_hex_scaled_jacobian(p));
  }
  return sj;
}

TEST(ReportPictures, EveryBoundaryQuadIsDrawnOnceWithTheLegend) {
  const HexMesh mesh = cube_block(5);
  std::vector<double> sj = quality(mesh);
  sj[0] = -0.5;  // an inverted hex: drawn red
  const Picture p = draw_hex_picture(mesh, sj);
  EXPECT_EQ(p.polygons, 6u * 25);
  EXPECT_EQ(count(p.svg, "<polygon "), 6u * 25);
  EXPECT_EQ(count(p.svg, "<svg "), 1u);
  EXPECT_EQ(count(p.svg, "</svg>"), 1u);
  EXPECT_EQ(count(p.svg, "<g "), count(p.svg, "</g>"));
  EXPECT_EQ(count(p.svg, "class=\"view\""), 2u);
  EXPECT_NE(p.svg.find("scaled Jacobian"), std::string::npos);
  EXPECT_EQ(count(p.svg, "<rect "), 11u);  // the legend: inverted, then 10 steps over (0, 1]
  EXPECT_EQ(p.svg.find("<script"), std::string::npos);
  EXPECT_EQ(p.svg.find("href"), std::string::npos);
  // Hex 0 touches three faces of the cube; the inverted colour shows on the ones it bounds.
  EXPECT_GE(count(p.svg, "fill=\"#"), 6u * 25 + 11);
  // Deterministic.
  EXPECT_EQ(draw_hex_picture(mesh, sj).svg, p.svg);
}

TEST(ReportPictures, ABlockStructureDrawsItsBoundaryFacesAndSingularLines) {
  // Two unit blocks side by side along x: 10 boundary faces, one shared face not drawn.
  BlockStructure blocks;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) blocks.nodes.push_back({0, {double(i), double(j), double(k)}, {}});
  const auto node = [](int i, int j, int k) { return std::uint32_t(i + 3 * (j + 2 * k)); };
  for (int b = 0; b < 2; ++b)
    blocks.blocks.push_back({{node(b, 0, 0), node(b + 1, 0, 0), node(b + 1, 1, 0), node(b, 1, 0), node(b, 0, 1),
                              node(b + 1, 0, 1), node(b + 1, 1, 1), node(b, 1, 1)}, 0, 1.0});
  constexpr int kFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (std::uint32_t b = 0; b < 2; ++b)
    for (const auto& f : kFaces) {
      BlockFace face;
      for (int k = 0; k < 4; ++k) face.nodes[k] = blocks.blocks[b].nodes[f[k]];
      face.blocks[0] = b;
      const bool shared = (b == 0 && f[0] == 1) || (b == 1 && f[0] == 3);
      if (shared && b == 1) continue;  // listed once, with both blocks
      if (shared) face.blocks[1] = 1;
      blocks.faces.push_back(face);
    }
  ASSERT_EQ(blocks.faces.size(), 11u);
  const Picture without = draw_blocks_picture(blocks, nullptr, nullptr);
  EXPECT_EQ(without.polygons, 10u);
  EXPECT_EQ(count(without.svg, "<polygon "), 10u);
  EXPECT_EQ(without.polylines, 0u);
  EXPECT_NE(without.svg.find("2 blocks, 10 boundary faces"), std::string::npos);

  // A tet mesh is needed only for the line's tet centroids: a line of no tets is its two ends.
  SingularityGraph graph;
  graph.lines.resize(1);
  graph.lines[0].valence = 3;
  graph.lines[0].ends[0].position = {1, 0.5, 0};
  graph.lines[0].ends[1].position = {1, 0.5, 1};
  const TetMesh empty;
  const Picture with = draw_blocks_picture(blocks, &empty, &graph);
  EXPECT_EQ(with.polylines, 2u);  // one line, in both views
  EXPECT_EQ(count(with.svg, "class=\"singular\""), 2u);
}

TEST(ReportPictures, TooManyQuadsAreNotDrawnButSaidSo) {
  const HexMesh mesh = cube_block(4);
  ReportPictureOptions options;
  options.max_quads = 50;
  const Picture p = draw_hex_picture(mesh, quality(mesh), options);
  EXPECT_EQ(p.polygons, 0u);
  EXPECT_NE(p.svg.find("96 boundary quads"), std::string::npos);
}

TEST(ReportPictures, TheReportWithoutStagesHasNoPicture) {
  const std::string html = format_report_html(nlohmann::json::object(), "t", nullptr);
  EXPECT_EQ(html.find("<polygon"), std::string::npos);
}

}  // namespace
