// The whole pipeline to the exported hex mesh: the demo's shipped journal and the cylinder O-grid,
// with the exports checked by VTK, gmsh and cgnscheck.
#include <gtest/gtest.h>

#include <fstream>

#include "dualblock/session/demo_model.h"
#include "dualblock/session/session.h"
#include "support/external_tools.h"
#include "unit/hex/hex_test_util.h"
#include "support/temp_dir.h"

using namespace dualblock;
using dualblock::testing::parse_keys;
using dualblock::testing::run_command;
using dualblock::testing::TempDir;
using nlohmann::json;

namespace {

// VTK reads the VTU back with the same hexes and its vtkMeshQuality agrees with ours.
void expect_vtk_agrees(const TempDir& dir, const std::filesystem::path& vtu, const HexStage& hex) {
  const auto script = dir.write("vtk_check.py", dualblock::testing::kVtkQualityCheck);
  const auto r = run_command("/usr/bin/python3 " + script.string() + " " + vtu.string());
  ASSERT_EQ(r.status, 0) << "python3-vtk9 is needed (scripts/setup installs it): " << r.output;
  const auto keys = parse_keys(r.output);
  EXPECT_EQ(std::stoul(keys.at("hexahedra")), hex.mesh.hexes.size());
  EXPECT_NEAR(std::stod(keys.at("min_quality")), hex.quality.min_scaled_jacobian, 1e-6);
  EXPECT_LT(std::stod(keys.at("max_diff")), 1e-6);
}

// gmsh reads the .msh back with the same hexes and boundary quads.
void expect_gmsh_reads(const TempDir& dir, const std::filesystem::path& msh, const HexStage& hex) {
  const auto out = dir.path() / "resaved.msh";
  const auto r = run_command("gmsh " + msh.string() + " -save -format msh22 -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(out);
  std::string line;
  while (std::getline(in, line) && line != "$Elements") {}
  std::size_t count = 0, hexes = 0, quads = 0;
  in >> count;
  std::getline(in, line);
  for (std::size_t i = 0; i < count && std::getline(in, line); ++i) {
    std::istringstream fields(line);
    int id = 0, type = 0;
    fields >> id >> type;
    hexes += type == 5;
    quads += type == 3;
  }
  EXPECT_EQ(hexes, hex.mesh.hexes.size());
  EXPECT_EQ(quads, hex.mesh.boundary.size());
}

void expect_cgnscheck_accepts(const std::filesystem::path& cgns) {
  const auto r = run_command("cgnscheck " + cgns.string());
  EXPECT_EQ(r.status, 0) << "cgnscheck (Debian cgns-convert) is needed: " << r.output;
  EXPECT_EQ(r.output.find("ERROR"), std::string::npos) << r.output;
}

TEST(HexPipeline, TheDemoJournalGivesAValidHexMesh) {
  TempDir dir;
  dir.write(kDemoModelName, kDemoModelGeo);
  const auto journal = dir.write(kDemoJournalName, kDemoJournal);
  Session session;
  const JournalRunResult result = run_journal(session, journal);
  ASSERT_TRUE(result.status.ok()) << result.status.error().message;
  const json r = session.report();
  EXPECT_EQ(r.at("validity").at("valid"), true);
  EXPECT_EQ(r.at("validity").at("dual_zones"), 16);
  EXPECT_EQ(r.at("blocks").at("count"), 4);
  EXPECT_EQ(r.at("blocks").at("conforming"), true);
  ASSERT_NE(session.hex(), nullptr);
  const HexStage& hex = *session.hex();
  EXPECT_EQ(hex.quality.inverted, 0u);
  // The report points at the worst hexes, worst first.
  const json& worst = r.at("hex").at("worst");
  ASSERT_EQ(worst.size(), 10u);
  EXPECT_DOUBLE_EQ(worst[0].at("scaled_jacobian").get<double>(), hex.quality.min_scaled_jacobian);
  for (std::size_t k = 1; k < worst.size(); ++k)
    EXPECT_LE(worst[k - 1].at("scaled_jacobian").get<double>(), worst[k].at("scaled_jacobian").get<double>());
  EXPECT_GT(hex.quality.min_scaled_jacobian, 0.3);
  EXPECT_LT(hex.quality.max_boundary_distance, 1e-6 * 4.0);  // of the part's size (4)
  const BoundaryProjector projector(session.model()->mesh, session.model()->geometry);
  dualblock::testing::expect_conforming(hex.mesh, projector, 1e-6 * 4.0);
  expect_vtk_agrees(dir, dir.path() / "part.vtu", hex);
  expect_gmsh_reads(dir, dir.path() / "part.msh", hex);
  expect_cgnscheck_accepts(dir.path() / "part.cgns");
}

TEST(HexPipeline, CylinderOGridHexesArePositiveAndOnTheCad) {
  TempDir dir;
  Session session;
  const auto journal = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / ".." / "e2e" / "cylinder_ogrid.jsonl";
  ASSERT_TRUE(run_journal(session, journal).status.ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "hex"}, {"size", 1.0}}, dir.path()).ok());
  ASSERT_TRUE(session.execute(json{{"cmd", "export"}, {"path", "cylinder.vtu"}}, dir.path()).ok());
  const HexStage& hex = *session.hex();
  EXPECT_EQ(hex.mesh.blocks.size(), 5u);
  EXPECT_EQ(hex.quality.inverted, 0u);
  EXPECT_GE(hex.quality.min_scaled_jacobian, 0.3);
  EXPECT_LT(hex.quality.max_boundary_distance, 1e-6 * 30.0);  // of the part's size (height 30)
  // Boundary nodes on the CAD: on the lateral surface r = 10 or a cap z = 0, 30.
  for (std::size_t p = 0; p < hex.mesh.points.size(); ++p) {
    if (hex.mesh.point_on[p].dim == 3) continue;
    const Vec3& x = hex.mesh.points[p];
    const double to_side = std::abs(std::hypot(x[0], x[1]) - 10.0);
    const double to_cap = std::min(std::abs(x[2]), std::abs(x[2] - 30.0));
    EXPECT_LT(std::min(to_side, to_cap), 1e-6 * 30.0) << p;
  }
  const BoundaryProjector projector(session.model()->mesh, session.model()->geometry);
  dualblock::testing::expect_conforming(hex.mesh, projector, 1e-6 * 30.0);
  expect_vtk_agrees(dir, dir.path() / "cylinder.vtu", hex);
}

TEST(HexPipeline, HexNeedsBlocksAndExportNeedsAHexMesh) {
  TempDir dir;
  Session session;
  auto no_hex = session.execute(json{{"cmd", "export"}, {"path", "x.vtu"}}, dir.path());
  ASSERT_FALSE(no_hex.ok());
  EXPECT_NE(no_hex.error().message.find("no hex mesh (run 'hex' first)"), std::string::npos) << no_hex.error().message;
  auto no_frame = session.execute(json{{"cmd", "hex"}, {"cells", 2}}, dir.path());
  ASSERT_FALSE(no_frame.ok());
  // Before any load the missing model is named first (issue 16).
  EXPECT_NE(no_frame.error().message.find("no model is loaded"), std::string::npos) << no_frame.error().message;
  auto both = session.execute(json{{"cmd", "hex"}, {"cells", 2}, {"size", 0.1}}, dir.path());
  ASSERT_FALSE(both.ok());
  auto bad_vtk = session.execute(json{{"cmd", "export"}, {"path", "mesh.vtk"}}, dir.path());
  ASSERT_FALSE(bad_vtk.ok());
  EXPECT_NE(bad_vtk.error().message.find("zones, blocks or sheets"), std::string::npos) << bad_vtk.error().message;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
