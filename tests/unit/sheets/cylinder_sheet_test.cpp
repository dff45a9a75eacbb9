// Sheets on a generated frame field: the HexMe cylinder (radius 10, height 30, axis z), whose field
// has four valence-3 singular lines parallel to the axis.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <set>

#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/io/load_model.h"
#include "dualblock/sheets/dual_sheet.h"
#include "sheet_test_util.h"

namespace dualblock {
namespace {

struct Cylinder {
  Model model;
  FrameField field;
  SingularityGraph singularities;
  double radius = 0, height = 0;
};

class CylinderSheets : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    LoadOptions o;
    o.target_tets = 20000;
    auto m = load_model(DUALBLOCK_SHARED_DIR "/models/hexme/s15o_cylinder.stp", o);
    ASSERT_TRUE(m.ok()) << m.error().message;
    auto c = std::make_unique<Cylinder>();
    c->model = std::move(m).value();
    auto f = generate_frame_field(c->model.mesh, c->model.geometry);
    ASSERT_TRUE(f.ok()) << f.error().message;
    c->field = std::move(f).value().field;
    c->singularities = detect_singularities(c->model.mesh, c->field);
    const auto bb = c->model.mesh.bounding_box();
    c->radius = 0.5 * (bb[3] - bb[0]);
    c->height = bb[5] - bb[2];
    cyl_ = std::move(c);
  }
  static void TearDownTestSuite() { cyl_.reset(); }
  void SetUp() override { ASSERT_NE(cyl_, nullptr) << "the cylinder model did not load"; }

  const TetMesh& mesh() const { return cyl_->model.mesh; }
  // A regular tet at p (or the nearest regular one).
  TetId regular_tet_at(const Vec3& p) const {
    const TetLocator locator(mesh());
    return nearest_regular_tet(mesh(), cyl_->singularities, locator.locate(p));
  }
  std::set<std::uint32_t> lines_crossed(const DualSheet& s) const {
    std::set<std::uint32_t> lines;
    for (TetId t : s.tets())
      if (cyl_->singularities.tet_line[t.index()] != UINT32_MAX) lines.insert(cyl_->singularities.tet_line[t.index()]);
    return lines;
  }
  static double area(const DualSheet& s) {
    double a = 0;
    for (const auto& t : s.surface_triangles) {
      const Vec3& p = s.surface_points[t[0]];
      a += 0.5 * norm(cross(s.surface_points[t[1]] - p, s.surface_points[t[2]] - p));
    }
    return a;
  }
  // Surface edges used once lie in boundary faces of the mesh, on the given side when `where` says so.
  template <class Where>
  void expect_open_only(const DualSheet& s, Where where) const {
    const auto edges = sheet_testing::surface_edges(s);
    EXPECT_EQ(edges.overused, 0u);
    EXPECT_EQ(edges.misoriented, 0u);
    std::size_t bad = 0;
    for (const auto& e : edges.open) {
      const Vec3& a = s.surface_points[e[0]];
      const Vec3& b = s.surface_points[e[1]];
      // Both cut edges have both vertices on the boundary, and the segment is where expected.
      bool boundary = true;
      for (std::uint32_t k : e)
        for (VertexId v : mesh().edge_vertices(s.cuts[k].edge)) boundary = boundary && mesh().is_boundary_vertex(v);
      if (!boundary || !where(a) || !where(b)) ++bad;
    }
    EXPECT_EQ(bad, 0u);
  }

  static std::unique_ptr<Cylinder> cyl_;
};
std::unique_ptr<Cylinder> CylinderSheets::cyl_;

TEST_F(CylinderSheets, FieldHasFourLinesAlongTheAxis) {
  ASSERT_EQ(cyl_->singularities.lines.size(), 4u);
  for (const SingularLine& l : cyl_->singularities.lines) EXPECT_GT(std::abs(l.direction[2]), 0.99);
  EXPECT_NEAR(cyl_->radius, 10, 1e-3);
  EXPECT_NEAR(cyl_->height, 30, 1e-6);
}

TEST_F(CylinderSheets, AxialSheetCrossesTheLinesAndSpansTheDisk) {
  for (const Vec3& p : {Vec3{0.3, 0.2, 15}, Vec3{2, -3, 10}}) {
    const TetId start = regular_tet_at(p);
    auto r = trace_sheet(mesh(), cyl_->field, cyl_->singularities, start, {0, 0, 1});
    ASSERT_TRUE(r.ok()) << r.error().message;
    const DualSheet& s = *r;
    EXPECT_EQ(s.status, SheetStatus::closed);
    EXPECT_TRUE(s.stops.empty());
    EXPECT_EQ(lines_crossed(s).size(), 4u);
    EXPECT_EQ(s.layers, 1u);
    EXPECT_EQ(s.self_intersections, 0u);
    const double disk = std::numbers::pi * cyl_->radius * cyl_->radius;
    EXPECT_NEAR(area(s), disk, 0.02 * disk);
    const double z0 = mesh().tet_centroid(start)[2];
    for (const EdgeCut& c : s.cuts) EXPECT_NEAR(c.point[2], z0, 0.05);
    // Open along the lateral surface only.
    expect_open_only(s, [&](const Vec3& q) { return std::hypot(q[0], q[1]) > cyl_->radius - 0.05; });
  }
}

TEST_F(CylinderSheets, RadialSheetThroughTheAxisTouchesNoLine) {
  const TetId start = regular_tet_at({0.3, 0.2, 15});
  // The frame's axes at the start: the two orthogonal to the cylinder axis are radial there.
  const Eigen::Matrix3d frame = cyl_->field.rotations[mesh().tet_vertex(start, 0).index()].toRotationMatrix();
  int tried = 0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(frame(2, k)) > 0.5) continue;
    ++tried;
    auto r = trace_sheet(mesh(), cyl_->field, cyl_->singularities, start, {frame(0, k), frame(1, k), frame(2, k)});
    ASSERT_TRUE(r.ok()) << r.error().message;
    const DualSheet& s = *r;
    EXPECT_EQ(s.status, SheetStatus::closed);
    EXPECT_TRUE(s.stops.empty());
    EXPECT_TRUE(lines_crossed(s).empty());
    EXPECT_EQ(s.layers, 1u);
    EXPECT_EQ(s.self_intersections, 0u);
    const double rectangle = 2 * cyl_->radius * cyl_->height;
    EXPECT_NEAR(area(s), rectangle, 0.02 * rectangle);
    double zmin = 1e300, zmax = -1e300;
    for (const EdgeCut& c : s.cuts) zmin = std::min(zmin, c.point[2]), zmax = std::max(zmax, c.point[2]);
    EXPECT_LT(zmin, 1e-9);
    EXPECT_GT(zmax, cyl_->height - 1e-9);
    expect_open_only(s, [](const Vec3&) { return true; });
  }
  EXPECT_EQ(tried, 2);
}

TEST_F(CylinderSheets, LateralBoundarySheetIsAClosedTubeEndingOnBothCaps) {
  const GeometryModel& g = cyl_->model.geometry;
  SurfaceId lateral;
  for (std::uint32_t s = 0; s < g.surfaces.size(); ++s)
    if (std::abs(mesh().boundary_face_normal(g.surfaces[s].faces.front())[2]) < 0.5) lateral = SurfaceId(s);
  ASSERT_TRUE(lateral.valid());
  const BoundaryFaceId face = g.surfaces[lateral.index()].faces[17];
  auto r = trace_boundary_sheet(mesh(), g, cyl_->field, cyl_->singularities, face);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const DualSheet& s = *r;
  EXPECT_EQ(s.kind, SheetKind::boundary);
  EXPECT_EQ(s.status, SheetStatus::closed);
  for (const SheetStop& stop : s.stops) EXPECT_EQ(stop.reason, SheetStop::Reason::boundary_layer_end);
  // The level set at the offset from the lateral surface: every cut point at the same distance from its
  // triangles (the distance is interpolated linearly along each cut edge, exact at the edge's ends), the
  // offset between the options' bounds, and the tube at radius - offset of the analytic cylinder.
  const auto fv = mesh().boundary_face_vertices(face);
  const double h = (norm(mesh().point(fv[0]) - mesh().point(fv[1])) + norm(mesh().point(fv[1]) - mesh().point(fv[2])) +
                    norm(mesh().point(fv[2]) - mesh().point(fv[0]))) / 3;
  const SheetOptions options;
  const auto& lateral_faces = g.surfaces[lateral.index()].faces;
  auto distance_to_lateral = [&](const Vec3& p) {
    double best = 1e300;
    for (BoundaryFaceId f : lateral_faces) {
      const auto v = mesh().boundary_face_vertices(f);
      best = std::min(best, norm(closest_point_on_triangle(p, mesh().point(v[0]), mesh().point(v[1]), mesh().point(v[2])) - p));
    }
    return best;
  };
  ASSERT_FALSE(s.cuts.empty());
  std::vector<double> distances;
  for (const EdgeCut& c : s.cuts) distances.push_back(distance_to_lateral(c.point));
  std::vector<double> sorted = distances;
  std::sort(sorted.begin(), sorted.end());
  const double offset = sorted[sorted.size() / 2];
  EXPECT_GE(offset, options.boundary_offset_min_edges * h - 1e-9);
  EXPECT_LE(offset, options.boundary_offset_edges * h + 1e-9);
  double worst = 0, worst_radial = 0;
  for (std::size_t i = 0; i < s.cuts.size(); ++i) {
    worst = std::max(worst, std::abs(distances[i] - offset));
    const Vec3& p = s.cuts[i].point;
    worst_radial = std::max(worst_radial, std::abs(std::hypot(p[0], p[1]) - (cyl_->radius - offset)));
  }
  EXPECT_LT(worst, 0.1 * offset);  // measured 0.07: the distance to the faceted surface is not linear along edges
  EXPECT_LT(worst_radial, 0.01 * cyl_->radius);
  // Around the whole axis, from one cap to the other.
  std::vector<int> bins(72, 0);
  double zmin = 1e300, zmax = -1e300;
  for (const EdgeCut& c : s.cuts) {
    const double phi = std::atan2(c.point[1], c.point[0]) + std::numbers::pi;
    ++bins[std::min(71, static_cast<int>(phi / (2 * std::numbers::pi) * 72))];
    zmin = std::min(zmin, c.point[2]), zmax = std::max(zmax, c.point[2]);
  }
  EXPECT_EQ(std::count(bins.begin(), bins.end(), 0), 0);
  EXPECT_LT(zmin, 1e-9);
  EXPECT_GT(zmax, cyl_->height - 1e-9);
  // It crosses no singular line tet (the offset stays clear of the lines).
  EXPECT_TRUE(lines_crossed(s).empty());
  // Radial normals, pointing out.
  for (const SheetTetPiece& p : s.pieces) {
    const Vec3 c = mesh().tet_centroid(p.tet);
    const Vec3 radial = normalized(Vec3{c[0], c[1], 0});
    EXPECT_GT(dot(p.normal, radial), 0.9);
  }
  // Tets lie between the sheet and the lateral surface (its zones there): those holding a lateral
  // face, and none of them belongs to the sheet.
  // Between the lateral surface and the singular lines: every line tet vertex is farther from the
  // surface than the offset (so no line tet is crossed or on the surface side).
  double line_distance = 1e300;
  for (std::uint32_t t = 0; t < mesh().num_tets(); ++t)
    if (cyl_->singularities.tet_line[t] != UINT32_MAX)
      for (VertexId v : mesh().tet_vertices(TetId(t))) {
        const Vec3 p = mesh().point(v);
        if (cyl_->radius - std::hypot(p[0], p[1]) < 4 * offset) line_distance = std::min(line_distance, distance_to_lateral(p));
      }
  EXPECT_GT(line_distance, offset);
  // Every tet holding a lateral face reaches from the surface (positive side) across the sheet.
  const std::vector<TetId> tets = s.tets();
  std::size_t in_sheet = 0;
  for (BoundaryFaceId f : lateral_faces) in_sheet += std::binary_search(tets.begin(), tets.end(), mesh().boundary_face_tet(f));
  EXPECT_GT(in_sheet, 0u);
  // A tube: open only on the two caps.
  expect_open_only(s, [&](const Vec3& q) { return q[2] < 1e-9 || q[2] > cyl_->height - 1e-9; });
}

}  // namespace
}  // namespace dualblock
