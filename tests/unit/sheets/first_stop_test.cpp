// end_at_first_stop: a trace that needs only its verdict ends after the wave of its first stop, and
// is exactly the whole trace's first waves; snap's search, which keeps only a closing sheet, gives
// the same sheet as before with its tries ended early.
#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>
#include <vector>

#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/sheets/scan_sheet.h"
#include "sheet_test_util.h"
#include "support/fixtures.h"

namespace dualblock {
namespace {

using fixtures::grid_cube;
using fixtures::make_mesh;
using sheet_testing::constant_field;
using sheet_testing::empty_graph;
using Quat = Eigen::Quaterniond;

// A singular line along z through the cells (ci, cj, *) of an n^3 grid.
SingularityGraph column_line(const TetMesh& mesh, int n, int ci, int cj) {
  SingularityGraph sing = empty_graph(mesh);
  SingularLine line;
  line.direction = {0, 0, 1};
  line.valence = 3;
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) {
    const std::uint32_t cell = t / 6, i = cell % n, j = (cell / n) % n;
    if (static_cast<int>(i) == ci && static_cast<int>(j) == cj) {
      sing.tet_class[t] = TetSingularity::line;
      sing.tet_line[t] = 0;
      line.tets.push_back(TetId(t));
    }
  }
  sing.lines.push_back(line);
  return sing;
}

// A piece as the whole trace and a partial one both describe it: its tet, wave, normal and cuts.
using PieceKey = std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, Vec3, std::vector<std::pair<std::uint32_t, double>>>;
PieceKey key_of(const DualSheet& s, const SheetTetPiece& p) {
  std::vector<std::pair<std::uint32_t, double>> cuts;
  for (int k = 0; k < p.num_cuts; ++k) cuts.push_back({s.cuts[p.cuts[k]].edge.value, s.cuts[p.cuts[k]].t});
  return {p.tet.value, p.piece, p.wave, p.normal, cuts};
}

bool same_sheet(const DualSheet& a, const DualSheet& b) {
  if (a.pieces.size() != b.pieces.size() || a.cuts.size() != b.cuts.size() || a.stops.size() != b.stops.size())
    return false;
  for (std::size_t i = 0; i < a.pieces.size(); ++i)
    if (key_of(a, a.pieces[i]) != key_of(b, b.pieces[i])) return false;
  for (std::size_t i = 0; i < a.stops.size(); ++i)
    if (a.stops[i].tet != b.stops[i].tet || a.stops[i].tets != b.stops[i].tets || a.stops[i].message != b.stops[i].message)
      return false;
  return a.surface_points == b.surface_points && a.surface_triangles == b.surface_triangles && a.status == b.status &&
         a.partial == b.partial && a.warnings == b.warnings;
}

TEST(FirstStop, APartialSheetIsTheWholeTracesFirstWaves) {
  const int n = 8;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = column_line(mesh, n, 3, 3);
  // Cell (3, 7, 7): the plane x = 3.5 h runs through the column, four cells away in y.
  const TetId start((3 + n * (7 + n * 7)) * 6 + 2);
  auto whole = trace_sheet(mesh, field, sing, start, {1, 0, 0});
  SheetOptions quick;
  quick.end_at_first_stop = true;
  auto partial = trace_sheet(mesh, field, sing, start, {1, 0, 0}, quick);
  ASSERT_TRUE(whole.ok() && partial.ok());
  EXPECT_FALSE(whole->partial);
  EXPECT_TRUE(partial->partial);
  EXPECT_EQ(whole->status, SheetStatus::stopped);
  EXPECT_EQ(partial->status, SheetStatus::stopped);  // the verdict
  EXPECT_LT(partial->waves, whole->waves);
  EXPECT_LT(partial->pieces.size(), whole->pieces.size());
  // Exactly the whole trace's pieces of the waves run.
  std::vector<PieceKey> expected, got;
  for (const SheetTetPiece& p : whole->pieces)
    if (p.wave < partial->waves) expected.push_back(key_of(*whole, p));
  for (const SheetTetPiece& p : partial->pieces) got.push_back(key_of(*partial, p));
  EXPECT_EQ(got, expected);
  // Its stop is one of the whole trace's, met by fewer tets so far.
  ASSERT_EQ(partial->stops.size(), 1u);
  ASSERT_EQ(whole->stops.size(), 1u);
  EXPECT_EQ(partial->stops[0].reason, SheetStop::Reason::singular_line);
  EXPECT_EQ(partial->stops[0].singular_entity, whole->stops[0].singular_entity);
  EXPECT_LT(partial->stops[0].tets, whole->stops[0].tets);
}

TEST(FirstStop, ASheetMeetingNoStopIsTheWholeOne) {
  const TetMesh mesh = make_mesh(grid_cube(6));
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = empty_graph(mesh);
  SheetOptions quick;
  quick.end_at_first_stop = true;
  auto whole = trace_sheet(mesh, field, sing, TetId(100), {0, 0, 1});
  auto same = trace_sheet(mesh, field, sing, TetId(100), {0, 0, 1}, quick);
  ASSERT_TRUE(whole.ok() && same.ok());
  EXPECT_EQ(whole->status, SheetStatus::closed);
  EXPECT_TRUE(same_sheet(*whole, *same));
}

// snap's tries end at their first stop; the sheet it gives is the whole one of the offset taken, or
// (none closing) the pick's own whole sheet.
TEST(FirstStop, SnapGivesWholeSheets) {
  const int n = 8;
  const double h = 1.0 / n;
  const TetMesh mesh = make_mesh(grid_cube(n));
  const FrameField field = constant_field(mesh, Quat::Identity());
  const SingularityGraph sing = column_line(mesh, n, 3, 3);
  const TetLocator locator(mesh);
  // x = 3.4 h runs through the column's cells: the sheet stops; 0.75 h away it passes beside them.
  const Vec3 pick{3.4 * h, 6.3 * h, 5.2 * h}, dir{1, 0, 0};
  auto snapped = trace_sheet_snapped(mesh, field, sing, locator, pick, dir, 2 * h);
  ASSERT_TRUE(snapped.ok()) << snapped.error().message;
  ASSERT_TRUE(snapped->snap && snapped->snap->offset);
  EXPECT_EQ(snapped->status, SheetStatus::closed);
  EXPECT_GT(snapped->snap->tried, 1u);  // the pick's own sheet stopped
  EXPECT_FALSE(snapped->partial);
  auto direct = trace_sheet(mesh, field, sing, locator, pick + *snapped->snap->offset * dir, dir);
  ASSERT_TRUE(direct.ok());
  DualSheet expected = *direct;
  EXPECT_TRUE(same_sheet(*snapped, expected));
  // Too narrow a radius: nothing closes, the pick's own sheet stays, whole.
  auto kept = trace_sheet_snapped(mesh, field, sing, locator, pick, dir, 0.1 * h);
  auto own = trace_sheet(mesh, field, sing, locator, pick, dir);
  ASSERT_TRUE(kept.ok() && own.ok());
  EXPECT_FALSE(kept->snap->offset);
  EXPECT_EQ(kept->status, SheetStatus::stopped);
  EXPECT_FALSE(kept->partial);
  own->warnings = kept->warnings;  // the snap's own warning
  EXPECT_TRUE(same_sheet(*kept, *own));
  EXPECT_EQ(kept->pieces.size(), own->pieces.size());
}

}  // namespace
}  // namespace dualblock
