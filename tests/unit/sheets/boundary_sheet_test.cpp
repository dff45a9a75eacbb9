#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dualblock/geometry/feature_detection.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "dualblock/sheets/dual_sheet.h"
#include "sheet_test_util.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;
using sheet_testing::constant_field;
using sheet_testing::empty_graph;
using Quat = Eigen::Quaterniond;

GeometryModel cube_geometry(const TetMesh& mesh) {
  auto g = build_topology_from_face_labels(mesh, detect_surface_labels(mesh));
  EXPECT_TRUE(g.ok());
  return std::move(g).value();
}

BoundaryFaceId face_with_normal(const TetMesh& mesh, const Vec3& n, std::size_t skip = 0) {
  for (std::uint32_t f = 0; f < mesh.num_boundary_faces(); ++f) {
    if (norm(mesh.boundary_face_normal(BoundaryFaceId(f)) - n) < 1e-9) {
      if (skip == 0) return BoundaryFaceId(f);
      --skip;
    }
  }
  return BoundaryFaceId();
}

bool touches(const TetMesh& mesh, TetId t, int axis, double value) {
  for (VertexId v : mesh.tet_vertices(t))
    if (std::abs(mesh.point(v)[axis] - value) < 1e-12) return true;
  return false;
}

// The offset of a boundary sheet picked on `face`: options.boundary_offset_edges mean edge lengths of
// the face (no singular line here to reduce it).
double expected_offset(const TetMesh& mesh, BoundaryFaceId face, const SheetOptions& options = {}) {
  const auto v = mesh.boundary_face_vertices(face);
  const double h = (norm(mesh.point(v[0]) - mesh.point(v[1])) + norm(mesh.point(v[1]) - mesh.point(v[2])) +
                    norm(mesh.point(v[2]) - mesh.point(v[0]))) / 3;
  return options.boundary_offset_edges * h;
}

// The tets that the plane {x[axis] = value} crosses (vertices strictly on both sides), ascending.
std::vector<TetId> tets_crossed_by_plane(const TetMesh& mesh, int axis, double value) {
  std::vector<TetId> out;
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
    bool below = false, above = false;
    for (VertexId v : mesh.tet_vertices(TetId(t))) {
      below = below || mesh.point(v)[axis] < value;
      above = above || mesh.point(v)[axis] > value;
    }
    if (below && above) out.push_back(TetId(t));
  }
  return out;
}

// The boundary sheet of `face` (normal +-e_axis) on the identity field of grid_cube(n) is the flat
// square at distance `offset` from the face, ending on the four neighbouring faces.
void expect_flat_square(const TetMesh& mesh, const DualSheet& s, int axis, double face_value, double offset, int n) {
  const double plane = face_value == 0 ? offset : 1 - offset;
  EXPECT_EQ(s.kind, SheetKind::boundary);
  EXPECT_EQ(s.status, SheetStatus::closed);
  for (const SheetStop& stop : s.stops) EXPECT_EQ(stop.reason, SheetStop::Reason::boundary_layer_end);
  ASSERT_FALSE(s.cuts.empty());
  for (const EdgeCut& c : s.cuts) EXPECT_NEAR(c.point[axis], plane, 1e-9);
  // Exactly the tets the plane crosses (one layer of cells away from the face)...
  const std::vector<TetId> crossed = tets_crossed_by_plane(mesh, axis, plane);
  EXPECT_EQ(s.tets(), crossed);
  EXPECT_EQ(crossed.size(), 6u * n * n);
  // ...and none of the first layer, which lies between the sheet and the face (its zones).
  std::size_t first_layer = 0, in_sheet = 0;
  const std::vector<TetId> tets = s.tets();
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
    if (!touches(mesh, TetId(t), axis, face_value)) continue;
    ++first_layer;
    in_sheet += std::binary_search(tets.begin(), tets.end(), TetId(t));
  }
  EXPECT_EQ(first_layer, 6u * n * n);
  EXPECT_EQ(in_sheet, 0u);
  // Normals: the field's axis along the face normal, pointing out.
  for (const SheetTetPiece& p : s.pieces) EXPECT_NEAR(p.normal[axis], face_value == 0 ? -1.0 : 1.0, 1e-12);
  // Watertight; open only along the four neighbouring faces.
  const auto edges = sheet_testing::surface_edges(s);
  EXPECT_EQ(edges.overused, 0u);
  EXPECT_EQ(edges.misoriented, 0u);
  EXPECT_EQ(edges.open.size(), 4u * 2 * n);  // each boundary cell side is cut by one segment per tet face
  for (const auto& e : edges.open) {
    const Vec3 a = s.surface_points[e[0]], b = s.surface_points[e[1]];
    bool side = false;
    for (int k = 0; k < 3; ++k) {
      if (k == axis) continue;
      for (double v : {0.0, 1.0}) side = side || (std::abs(a[k] - v) < 1e-12 && std::abs(b[k] - v) < 1e-12);
    }
    EXPECT_TRUE(side);
  }
}

TEST(BoundarySheet, CubeFaceSheetIsTheFlatSquareAtTheOffset) {
  const int n = 8;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const GeometryModel geometry = cube_geometry(mesh);
  ASSERT_EQ(geometry.surfaces.size(), 6u);
  ASSERT_EQ(geometry.count_curves(CurveKind::sharp), 12u);
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  // From every face of the cube, at a few of its boundary faces (corner, edge and inner ones).
  for (int axis = 0; axis < 3; ++axis) {
    for (double face_value : {0.0, 1.0}) {
      Vec3 normal{0, 0, 0};
      normal[axis] = face_value == 0 ? -1 : 1;
      for (std::size_t skip : {0u, 7u, 61u, 127u}) {
        const BoundaryFaceId face = face_with_normal(mesh, normal, skip);
        ASSERT_TRUE(face.valid());
        const double offset = expected_offset(mesh, face);
        // Strictly between grid planes (1 and 2 cells from the face), so the cuts are not snapped.
        ASSERT_GT(offset, 1.0 / n + 1e-3);
        ASSERT_LT(offset, 2.0 / n - 1e-3);
        auto r = trace_boundary_sheet(mesh, geometry, field, sing, face);
        ASSERT_TRUE(r.ok()) << r.error().message;
        SCOPED_TRACE(::testing::Message() << "axis " << axis << " face " << face_value << " skip " << skip);
        EXPECT_NEAR(r->start_normal[axis], normal[axis], 1e-12);
        expect_flat_square(mesh, *r, axis, face_value, offset, n);
      }
    }
  }
}

TEST(BoundarySheet, OffsetFollowsTheOptions) {
  const int n = 8;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const GeometryModel geometry = cube_geometry(mesh);
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  SheetOptions options;
  options.boundary_offset_edges = 2.5;  // 2.5 * 1.138 / 8 = 0.356: between the 2nd and 3rd grid planes
  const BoundaryFaceId face = face_with_normal(mesh, {0, 0, -1}, 20);
  ASSERT_TRUE(face.valid());
  const double offset = expected_offset(mesh, face, options);
  ASSERT_GT(offset, 2.0 / n + 1e-3);
  ASSERT_LT(offset, 3.0 / n - 1e-3);
  auto r = trace_boundary_sheet(mesh, geometry, field, sing, face, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  for (const EdgeCut& c : r->cuts) EXPECT_NEAR(c.point[2], offset, 1e-9);
  EXPECT_EQ(r->tets(), tets_crossed_by_plane(mesh, 2, offset));
  // Two layers of cells between the sheet and the face.
  const std::vector<TetId> tets = r->tets();
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
    double zmax = 0;
    for (VertexId v : mesh.tet_vertices(TetId(t))) zmax = std::max(zmax, mesh.point(v)[2]);
    if (zmax < 2.0 / n + 1e-12) EXPECT_FALSE(std::binary_search(tets.begin(), tets.end(), TetId(t)));
  }
}

TEST(BoundarySheet, TiltedFieldStillGivesTheLevelSet) {
  // A field tilted by 20 degrees about x: a traced plane would tilt; the boundary sheet stays the level
  // set at the offset from z = 0 (its sides are the layer's), and its normals are the level set's,
  // pointing to the surface, not the field's tilted axis.
  const int n = 6;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const GeometryModel geometry = cube_geometry(mesh);
  const Quat q(Eigen::AngleAxisd(20 * std::numbers::pi / 180, Eigen::Vector3d::UnitX()));
  const FrameField field = constant_field(mesh, q);
  const SingularityGraph sing = empty_graph(mesh);
  const BoundaryFaceId face = face_with_normal(mesh, {0, 0, -1}, 40);
  ASSERT_TRUE(face.valid());
  auto r = trace_boundary_sheet(mesh, geometry, field, sing, face);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const DualSheet& s = *r;
  EXPECT_EQ(s.status, SheetStatus::closed);
  EXPECT_TRUE(s.stops.empty());
  const double offset = expected_offset(mesh, face);
  for (const EdgeCut& c : s.cuts) EXPECT_NEAR(c.point[2], offset, 1e-9);
  EXPECT_EQ(s.tets(), tets_crossed_by_plane(mesh, 2, offset));
  for (const SheetTetPiece& p : s.pieces) {
    EXPECT_NEAR(p.normal[2], -1.0, 1e-9);
    EXPECT_NEAR(std::hypot(p.normal[0], p.normal[1]), 0.0, 1e-6);
  }
  for (const EdgeCut& c : s.cuts) EXPECT_LT(c.normal[2], 0.0);  // from the outer end to the surface end
}

TEST(BoundarySheet, CornerFaceStartsInTheLayer) {
  // Every boundary face of grid_cube(3): the face's tet lies between the sheet and the surface, so the
  // start moves to a crossed tet (one cell further in).
  const int n = 3;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const GeometryModel geometry = cube_geometry(mesh);
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  for (std::uint32_t f = 0; f < mesh.num_boundary_faces(); ++f) {
    const BoundaryFaceId face(f);
    auto r = trace_boundary_sheet(mesh, geometry, field, sing, face);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->status, SheetStatus::closed);
    const Vec3 normal = mesh.boundary_face_normal(face);
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(normal[k]) > std::abs(normal[axis])) axis = k;
    const double offset = expected_offset(mesh, face);
    const double plane = normal[axis] < 0 ? offset : 1 - offset;
    EXPECT_EQ(r->tets(), tets_crossed_by_plane(mesh, axis, plane));
    EXPECT_EQ(r->tets().size(), 6u * n * n);
    for (const EdgeCut& c : r->cuts) EXPECT_NEAR(c.point[axis], plane, 1e-9);
  }
}

TEST(BoundarySheet, BadFaceIsAnError) {
  const TetMesh mesh = make_mesh(grid_cube(2));
  const GeometryModel geometry = cube_geometry(mesh);
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  auto r = trace_boundary_sheet(mesh, geometry, field, sing, BoundaryFaceId(static_cast<std::uint32_t>(mesh.num_boundary_faces())));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("boundary face"), std::string::npos);
}

TEST(BoundarySheet, ChosenOffsetReplacesTheAutomaticOne) {
  const int n = 8;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const GeometryModel geometry = cube_geometry(mesh);
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  const BoundaryFaceId face = face_with_normal(mesh, {0, 0, -1}, 20);
  ASSERT_TRUE(face.valid());
  BoundarySheetChoice choice;
  choice.offset = 0.3;  // between the grid planes 0.25 and 0.375
  auto r = trace_boundary_sheet(mesh, geometry, field, sing, face, {}, choice);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->status, SheetStatus::closed);
  EXPECT_DOUBLE_EQ(r->boundary_offset, 0.3);
  for (const EdgeCut& c : r->cuts) EXPECT_NEAR(c.point[2], 0.3, 1e-9);
  EXPECT_EQ(r->tets(), tets_crossed_by_plane(mesh, 2, 0.3));
}

TEST(BoundarySheet, ChosenSurfacesAreFollowedAcrossTheirSharpCurve) {
  // The faces z = 0 and x = 0 as one layer: the sheet is the L of points at distance 0.3 from both,
  // z = 0.3 over x > 0.3 and x = 0.3 over z > 0.3, turning along the shared edge's offset.
  const int n = 8;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const GeometryModel geometry = cube_geometry(mesh);
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  const BoundaryFaceId bottom = face_with_normal(mesh, {0, 0, -1}, 20);
  const BoundaryFaceId side = face_with_normal(mesh, {-1, 0, 0}, 20);
  ASSERT_TRUE(bottom.valid() && side.valid());
  BoundarySheetChoice choice;
  choice.surfaces = {geometry.face_surface[side.index()]};
  choice.offset = 0.3;
  auto r = trace_boundary_sheet(mesh, geometry, field, sing, bottom, {}, choice);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->status, SheetStatus::closed);
  std::size_t on_bottom = 0, on_side = 0;
  for (const EdgeCut& c : r->cuts) {
    const double x = c.point[0], z = c.point[2];
    EXPECT_GT(x, 0.3 - 1.0 / n);
    EXPECT_GT(z, 0.3 - 1.0 / n);
    EXPECT_LT(std::min(x, z), 0.3 + 1.0 / n);
    if (x > 0.3 + 1.0 / n) {
      EXPECT_NEAR(z, 0.3, 1e-9);
      ++on_bottom;
    }
    if (z > 0.3 + 1.0 / n) {
      EXPECT_NEAR(x, 0.3, 1e-9);
      ++on_side;
    }
  }
  EXPECT_GT(on_bottom, 0u);
  EXPECT_GT(on_side, 0u);
  // The pieces take the field's axis along each face's normal.
  for (const SheetTetPiece& p : r->pieces) EXPECT_NEAR(std::abs(p.normal[0]) + std::abs(p.normal[2]), 1.0, 1e-9);
  // Neither face alone gives this sheet: without the choice it is flat.
  auto flat = trace_boundary_sheet(mesh, geometry, field, sing, bottom, {}, BoundarySheetChoice{{}, 0.3});
  ASSERT_TRUE(flat.ok());
  for (const EdgeCut& c : flat->cuts) EXPECT_NEAR(c.point[2], 0.3, 1e-9);
}

TEST(BoundarySheet, BadChoiceIsAnError) {
  const TetMesh mesh = make_mesh(grid_cube(2));
  const GeometryModel geometry = cube_geometry(mesh);
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  auto unknown = trace_boundary_sheet(mesh, geometry, field, sing, BoundaryFaceId(0), {}, BoundarySheetChoice{{SurfaceId(99)}, {}});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("surface 99 does not exist"), std::string::npos) << unknown.error().message;
  auto negative = trace_boundary_sheet(mesh, geometry, field, sing, BoundaryFaceId(0), {}, BoundarySheetChoice{{}, -1.0});
  ASSERT_FALSE(negative.ok());
  EXPECT_NE(negative.error().message.find("offset"), std::string::npos);
}

// When the automatic offset's sheet stops, offsets up to 3 edge lengths are tried and the first that
// closes is taken. Two lines along x over the bottom face (n 16, cell c): one in the cells z [2c, 3c],
// one in z [5c, 6c], beyond the rule's reach (3 edge lengths). With boundary_offset_min_edges 2 the rule
// passes beyond the first (to its far vertices + 2 edges, 5.3c) and so runs into the second; 1.5 edges
// (1.7c) passes under both and closes.
TEST(BoundarySheet, AStoppedAutomaticOffsetTriesOthersThatClose) {
  const int n = 16;
  const double c = 1.0 / n;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const GeometryModel geometry = cube_geometry(mesh);
  const FrameField field = constant_field(mesh, Quat::Identity());
  SingularityGraph sing = empty_graph(mesh);
  const auto in_cells = [&](TetId t, double y0, double z0) {
    for (VertexId v : mesh.tet_vertices(t)) {
      const Vec3& p = mesh.point(v);
      if (p[1] < y0 - 1e-9 || p[1] > y0 + c + 1e-9 || p[2] < z0 - 1e-9 || p[2] > z0 + c + 1e-9) return false;
    }
    return true;
  };
  for (std::uint32_t line = 0; line < 2; ++line) {
    SingularLine l;
    l.direction = {1, 0, 0};
    l.valence = 3;
    for (std::uint32_t t = 0; t < mesh.num_tets(); ++t)
      if (in_cells(TetId(t), 7 * c, (line == 0 ? 2 : 5) * c)) {
        sing.tet_class[t] = TetSingularity::line;
        sing.tet_line[t] = line;
        l.tets.push_back(TetId(t));
      }
    ASSERT_FALSE(l.tets.empty());
    sing.lines.push_back(l);
  }
  const BoundaryFaceId face = face_with_normal(mesh, {0, 0, -1}, 20);
  ASSERT_TRUE(face.valid());
  const double h = expected_offset(mesh, face) / 1.5;
  SheetOptions options;
  options.boundary_offset_min_edges = 2.0;
  auto r = trace_boundary_sheet(mesh, geometry, field, sing, face, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_NEAR(r->boundary_offset_rule, 3 * c + 2 * h, 1e-9);  // beyond the first line's far vertices
  EXPECT_EQ(r->status, SheetStatus::closed);
  EXPECT_NEAR(r->boundary_offset, 1.5 * h, 1e-9);  // the first offset tried
  for (const EdgeCut& cut : r->cuts) EXPECT_NEAR(cut.point[2], 1.5 * h, 1e-9);
  // Without the tries: the rule's sheet, stopped on the second line.
  options.boundary_offset_tries.clear();
  auto stopped = trace_boundary_sheet(mesh, geometry, field, sing, face, options);
  ASSERT_TRUE(stopped.ok());
  EXPECT_EQ(stopped->status, SheetStatus::stopped);
  EXPECT_NEAR(stopped->boundary_offset, 3 * c + 2 * h, 1e-9);
  ASSERT_FALSE(stopped->stops.empty());
  EXPECT_EQ(stopped->stops[0].reason, SheetStop::Reason::singular_line);
  EXPECT_EQ(stopped->stops[0].singular_entity, 1u);
}

}  // namespace
}  // namespace dualblock
