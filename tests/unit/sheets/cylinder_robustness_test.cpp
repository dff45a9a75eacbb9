// Regression: sheets through the axis of the HexMe cylinder (radius 10, height 30, axis z; four
// valence-3 singular lines parallel to the axis at about 0, 90, 180 and 270 degrees) with normal
// (1,-1,0) are the plane x = y at every height. A face trace started from a cut clamped onto a vertex
// used to give the third vertex of the face the side of a or b whatever its distance to the sheet;
// at some heights (15.3, 20, ...) that put vertices an edge length off the sheet on the wrong side,
// the sheet drifted, folded, reached singular lines 2 and 3 and swept ~12,500 of 30,000 tets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "dualblock/frame/generate_frame_field.h"
#include "dualblock/io/load_model.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/singularity/singularity_graph.h"

namespace dualblock {
namespace {

struct Cylinder30k {
  Model model;
  FrameField field;
  SingularityGraph singularities;
  double mean_edge = 0;
};

class CylinderRobustness : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    LoadOptions o;
    o.target_tets = 30000;
    auto m = load_model(DUALBLOCK_SHARED_DIR "/models/hexme/s15o_cylinder.stp", o);
    ASSERT_TRUE(m.ok()) << m.error().message;
    auto c = std::make_unique<Cylinder30k>();
    c->model = std::move(m).value();
    auto f = generate_frame_field(c->model.mesh, c->model.geometry);
    ASSERT_TRUE(f.ok()) << f.error().message;
    c->field = std::move(f).value().field;
    c->singularities = detect_singularities(c->model.mesh, c->field);
    const TetMesh& mesh = c->model.mesh;
    double sum = 0;
    for (std::uint32_t e = 0; e < mesh.num_edges(); ++e) {
      const auto ev = mesh.edge_vertices(EdgeId(e));
      sum += norm(mesh.point(ev[1]) - mesh.point(ev[0]));
    }
    c->mean_edge = sum / static_cast<double>(mesh.num_edges());
    cyl_ = std::move(c);
  }
  static void TearDownTestSuite() { cyl_.reset(); }
  void SetUp() override { ASSERT_NE(cyl_, nullptr) << "the cylinder model did not load"; }

  static inline std::unique_ptr<Cylinder30k> cyl_;
};

TEST_F(CylinderRobustness, SheetThroughTheAxisIsThePlaneXEqualsYAtEveryHeight) {
  const TetMesh& mesh = cyl_->model.mesh;
  ASSERT_GT(cyl_->singularities.lines.size(), 0u);
  const TetLocator locator(mesh);
  const Vec3 n{1 / std::sqrt(2.0), -1 / std::sqrt(2.0), 0};
  const double tolerance = 2 * cyl_->mean_edge;
  std::vector<std::size_t> counts;
  for (const double z : {5.0, 10.0, 15.3, 20.0, 25.0}) {
    SCOPED_TRACE(::testing::Message() << "picked at (0.3, 0.2, " << z << ")");
    const Vec3 pick{0.3, 0.2, z};
    ASSERT_TRUE(locator.inside(pick));
    auto r = trace_sheet(mesh, cyl_->field, cyl_->singularities, locator, pick, {1, -1, 0});
    ASSERT_TRUE(r.ok()) << r.error().message;
    const DualSheet& s = r.value();
    EXPECT_EQ(s.status, SheetStatus::closed);
    EXPECT_TRUE(s.stops.empty()) << s.stops.size() << " stops, first: " << s.stops.front().message;
    EXPECT_EQ(s.self_intersections, 0u);
    double worst = 0;
    Vec3 at{};
    for (const EdgeCut& c : s.cuts) {
      const double d = std::abs(dot(n, c.point));  // the plane x = y goes through the axis
      if (d > worst) worst = d, at = c.point;
    }
    EXPECT_LE(worst, tolerance) << "cut point (" << at[0] << ", " << at[1] << ", " << at[2] << ") is " << worst
                                << " from the plane x = y (mean edge " << cyl_->mean_edge << ")";
    counts.push_back(s.tets().size());
  }
  std::vector<std::size_t> sorted = counts;
  std::sort(sorted.begin(), sorted.end());
  const double median = static_cast<double>(sorted[sorted.size() / 2]);
  for (std::size_t k = 0; k < counts.size(); ++k)
    EXPECT_LE(std::abs(static_cast<double>(counts[k]) - median), 0.1 * median)
        << "pick " << k << ": " << counts[k] << " tets, median " << median;
}

}  // namespace
}  // namespace dualblock
