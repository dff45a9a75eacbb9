#include "dualblock/geometry/classification_check.h"

#include <gtest/gtest.h>

#include <string>

#include "dualblock/geometry/feature_detection.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;

class ClassificationCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    auto g = build_topology_from_face_labels(mesh_, detect_surface_labels(mesh_));
    ASSERT_TRUE(g.ok());
    good_ = std::move(g).value();
    ASSERT_TRUE(check_classification(mesh_, good_).ok());
  }
  // The message of a failing check (fails the test if the check passes).
  std::string failure(const GeometryModel& g) {
    const Status s = check_classification(mesh_, g);
    EXPECT_FALSE(s.ok());
    return s.ok() ? std::string() : s.error().message;
  }

  TetMesh mesh_ = make_mesh(grid_cube(3));  // vertex 21 = (1/3,1/3,1/3) is interior, 5 = (1/3,1/3,0) on z=0
  GeometryModel good_;
};

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST_F(ClassificationCheck, InteriorVertexOnASurface) {
  GeometryModel g = good_;
  g.vertex_classification[21] = {2, 0};
  const std::string m = failure(g);
  EXPECT_TRUE(contains(m, "vertex 21 is interior but classified on surface 0")) << m;
  EXPECT_TRUE(contains(m, "(1 problem in")) << m;
}

TEST_F(ClassificationCheck, BoundaryVerticesInTheVolumeAreCounted) {
  GeometryModel g = good_;
  g.vertex_classification[5] = {3, 0};
  g.vertex_classification[6] = {3, 0};
  g.vertex_classification[1] = {3, 0};
  const std::string m = failure(g);
  // Vertex 1 is the first offender; it is also an end of curve segments, which counts as well.
  EXPECT_TRUE(contains(m, "vertex 1 is on the boundary but classified on volume 0")) << m;
  EXPECT_TRUE(contains(m, "(5 problems in")) << m;
}

TEST_F(ClassificationCheck, IdOutOfRange) {
  GeometryModel g = good_;
  g.vertex_classification[5] = {2, 6};
  EXPECT_TRUE(contains(failure(g), "vertex 5 is classified on surface 6 out of range (6)"));
  g = good_;
  g.curves[3].vertices[1] = GeomVertexId(8);
  EXPECT_TRUE(contains(failure(g), "curve 3 refers to geometric vertex 8 out of range (8)"));
}

TEST_F(ClassificationCheck, FaceOnTheWrongSurface) {
  GeometryModel g = good_;
  const BoundaryFaceId f = g.surfaces[2].faces[0];
  g.face_surface[f.index()] = SurfaceId(3);
  const std::string m = failure(g);
  EXPECT_TRUE(contains(m, "boundary face " + std::to_string(f.index()) + " is on surface 3 but not in its face list")) << m;
}

TEST_F(ClassificationCheck, FaceListedTwice) {
  GeometryModel g = good_;
  const BoundaryFaceId f = g.surfaces[2].faces[0];
  g.surfaces[4].faces.push_back(f);
  EXPECT_TRUE(contains(failure(g), "boundary face " + std::to_string(f.index()) + " is listed by 2 surfaces"));
}

TEST_F(ClassificationCheck, SegmentNotOnTheBoundary) {
  GeometryModel g = good_;
  g.curves[0].segments.push_back({VertexId(0), VertexId(21)});
  EXPECT_TRUE(contains(failure(g), "segment (0, 21) of curve 0 is not an edge of the boundary"));
}

TEST_F(ClassificationCheck, SegmentVertexOnAnotherCurve) {
  GeometryModel g = good_;
  const auto segment = g.curves[1].segments[1];  // interior to curve 1 on both ends for n = 3
  g.curves[0].segments.push_back(segment);
  const std::string m = failure(g);
  EXPECT_TRUE(contains(m, "of curve 0: vertex")) << m;
  EXPECT_TRUE(contains(m, "is classified on curve 1, not on the curve or its end vertices")) << m;
  EXPECT_TRUE(contains(m, "(2 problems in")) << m;
}

TEST_F(ClassificationCheck, WrongArraySizes) {
  GeometryModel g = good_;
  g.vertex_classification.pop_back();
  EXPECT_TRUE(contains(failure(g), "vertex classification has 63 entries for 64 mesh vertices"));
  g = good_;
  g.face_surface.clear();
  EXPECT_TRUE(contains(failure(g), "face surfaces has 0 entries for 108 boundary faces"));
}

}  // namespace
}  // namespace dualblock
