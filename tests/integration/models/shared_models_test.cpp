// Every shared CAD model loads, meshes and classifies consistently.
#include <gtest/gtest.h>

#include <set>

#include "dualblock/geometry/classification_check.h"
#include "dualblock/io/load_model.h"
#include "dualblock/session/report.h"
#include "support/temp_dir.h"

using namespace dualblock;
using dualblock::testing::shared_model;

namespace {

Model load_or_fail(const std::filesystem::path& path, std::size_t tets) {
  LoadOptions options;
  options.target_tets = tets;
  auto model = load_model(path, options);
  EXPECT_TRUE(model.ok()) << (model.ok() ? "" : model.error().message);
  if (!model.ok()) return Model{};
  return std::move(*model);
}

// The invariants every loaded model keeps.
void expect_consistent(const Model& model) {
  const TetMesh& mesh = model.mesh;
  const GeometryModel& geo = model.geometry;
  ASSERT_GT(mesh.num_tets(), 0u);
  const Status check = check_classification(mesh, geo);
  EXPECT_TRUE(check.ok()) << (check.ok() ? "" : check.error().message);
  // Every boundary vertex on a surface, curve or vertex; no interior vertex on the boundary.
  for (std::uint32_t v = 0; v < mesh.num_vertices(); ++v) {
    const auto& c = geo.vertex_classification[v];
    if (mesh.is_boundary_vertex(VertexId(v)))
      EXPECT_LT(c.dim, 3) << "boundary vertex " << v << " is classified interior";
    else
      EXPECT_EQ(c.dim, 3) << "interior vertex " << v << " is classified on the boundary";
  }
  // Every boundary triangle on exactly one surface, listed there once.
  std::vector<int> listed(mesh.num_boundary_faces(), 0);
  for (std::size_t s = 0; s < geo.surfaces.size(); ++s)
    for (BoundaryFaceId f : geo.surfaces[s].faces) {
      ++listed[f.index()];
      EXPECT_EQ(geo.face_surface[f.index()].index(), s);
    }
  for (std::size_t f = 0; f < listed.size(); ++f) EXPECT_EQ(listed[f], 1) << "boundary face " << f;
  // Every tet positive.
  for (std::uint32_t t = 0; t < mesh.num_tets(); ++t) ASSERT_GT(mesh.tet_volume(TetId(t)), 0.0);
}

class HexmeModel : public ::testing::TestWithParam<const char*> {};

TEST_P(HexmeModel, LoadsAt20kTetsWithConsistentClassification) {
  const Model model = load_or_fail(shared_model(std::string("hexme/") + GetParam()), 20000);
  expect_consistent(model);
  // The target count is met within a factor of two either way.
  EXPECT_GT(model.mesh.num_tets(), 10000u);
  EXPECT_LT(model.mesh.num_tets(), 40000u);
  EXPECT_EQ(model.geometry.source, "cad");
  EXPECT_NE(model.geometry.cad, nullptr);
  ASSERT_TRUE(model.info.gmsh.has_value());
  EXPECT_EQ(model.info.gmsh->version, "4.8.4");
  EXPECT_EQ(model.info.gmsh->algorithm3d, 1);
  EXPECT_EQ(model.info.gmsh->threads, 1);
}

INSTANTIATE_TEST_SUITE_P(SharedModels, HexmeModel,
                         ::testing::Values("i06o_m6.step", "i11o_s1.step", "i18o_s22.step", "n03o_skijump_box_cyl.geo",
                                           "s01o_cube.geo", "s02o_prism.geo", "s03o_pentagon.geo",
                                           "s05o_cube_sphere.geo", "s08o_cross_cyls_dr.geo", "s09o_bridge.step",
                                           "s11o_cube_cyl.stp", "s12o_cube_rounded_1.stp", "s15o_cylinder.stp",
                                           "s16o_torus.stp", "s17o_sphere.stp"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST(SharedModels, RotatedCubeHasTheCubeTopology) {
  const Model model = load_or_fail(shared_model("hexme/s01o_cube.geo"), 20000);
  const auto& geo = model.geometry;
  EXPECT_EQ(geo.vertices.size(), 8u);
  EXPECT_EQ(geo.curves.size(), 12u);
  EXPECT_EQ(geo.count_curves(CurveKind::sharp), 12u);
  EXPECT_EQ(geo.surfaces.size(), 6u);
  EXPECT_EQ(geo.volumes.size(), 1u);
  for (const auto& v : geo.vertices) {
    EXPECT_TRUE(v.corner);
    EXPECT_EQ(v.curves.size(), 3u);
  }
  for (const auto& c : geo.curves) {
    EXPECT_EQ(c.surfaces.size(), 2u);
    EXPECT_NEAR(c.max_dihedral_deg, 90.0, 1e-6);
  }
  const auto counts = count_classification(geo);
  EXPECT_EQ(counts.on_vertex, 8u);
  EXPECT_NEAR(model.mesh.total_volume(), 1.0, 1e-9);  // a unit cube, whatever its rotation
}

TEST(SharedModels, CylinderSeamIsASeam) {
  const Model model = load_or_fail(shared_model("hexme/s15o_cylinder.stp"), 20000);
  const auto& geo = model.geometry;
  EXPECT_EQ(geo.surfaces.size(), 3u);
  EXPECT_EQ(geo.curves.size(), 3u);
  EXPECT_EQ(geo.count_curves(CurveKind::seam), 1u);
  EXPECT_EQ(geo.count_curves(CurveKind::sharp), 2u);
  for (const auto& c : geo.curves)
    if (c.kind == CurveKind::seam) EXPECT_EQ(c.surfaces.size(), 1u);
  // The seam's end vertices sit on the two circles but are no corners.
  for (const auto& v : geo.vertices) EXPECT_FALSE(v.corner);
}

TEST(SharedModels, CadProjectionLandsOnTheSurface) {
  const Model model = load_or_fail(shared_model("hexme/s15o_cylinder.stp"), 20000);
  const auto& geo = model.geometry;
  ASSERT_NE(geo.cad, nullptr);
  // The lateral surface is the one bounded by the seam; project a boundary vertex's offset point.
  for (std::size_t s = 0; s < geo.surfaces.size(); ++s) {
    const auto f = geo.surfaces[s].faces.front();
    const auto fv = model.mesh.boundary_face_vertices(f);
    const Vec3 c = (1.0 / 3.0) * (model.mesh.point(fv[0]) + model.mesh.point(fv[1]) + model.mesh.point(fv[2]));
    const Vec3 moved = c + 0.5 * model.mesh.boundary_face_normal(f);
    const Vec3 p = geo.cad->project_on_surface(SurfaceId(static_cast<std::uint32_t>(s)), moved);
    // Projecting again does not move it: it is on the surface.
    const Vec3 q = geo.cad->project_on_surface(SurfaceId(static_cast<std::uint32_t>(s)), p);
    EXPECT_LT(norm(p - q), 1e-9);
    EXPECT_LT(norm(p - c), norm(moved - c));
  }
}

TEST(SharedModels, SizeOptionControlsTheMesh) {
  LoadOptions coarse, fine;
  coarse.size = 0.2;
  fine.size = 0.1;
  auto a = load_model(shared_model("hexme/s01o_cube.geo"), coarse);
  auto b = load_model(shared_model("hexme/s01o_cube.geo"), fine);
  ASSERT_TRUE(a.ok() && b.ok());
  // Halving the size gives about eight times the tets.
  const double ratio = double(b->mesh.num_tets()) / double(a->mesh.num_tets());
  EXPECT_GT(ratio, 5.0);
  EXPECT_LT(ratio, 11.0);
  EXPECT_DOUBLE_EQ(a->info.gmsh->size, 0.2);
}

TEST(SharedModels, MeshingIsDeterministic) {
  const Model a = load_or_fail(shared_model("hexme/s11o_cube_cyl.stp"), 8000);
  const Model b = load_or_fail(shared_model("hexme/s11o_cube_cyl.stp"), 8000);
  ASSERT_EQ(a.mesh.num_tets(), b.mesh.num_tets());
  ASSERT_EQ(a.mesh.num_vertices(), b.mesh.num_vertices());
  for (std::uint32_t v = 0; v < a.mesh.num_vertices(); ++v) ASSERT_EQ(a.mesh.point(VertexId(v)), b.mesh.point(VertexId(v)));
  EXPECT_EQ(a.geometry.vertex_classification, b.geometry.vertex_classification);
}

TEST(SharedModels, GmdsSampleReadsWithFramesAndColours) {
  auto model = load_model(shared_model("gmds/simpleCubeV2_FF.vtk"));
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->mesh.num_vertices(), 249u);
  EXPECT_EQ(model->mesh.num_tets(), 789u);
  ASSERT_TRUE(model->frame_axes.has_value());
  EXPECT_EQ(model->frame_axes->size(), 249u);
  ASSERT_TRUE(model->sing_tet.has_value());
  EXPECT_EQ(model->sing_tet->size(), 789u);
  EXPECT_EQ(model->geometry.source, "colors");
  EXPECT_EQ(model->geometry.vertices.size(), 8u);
  EXPECT_EQ(model->geometry.curves.size(), 12u);
  EXPECT_EQ(model->geometry.surfaces.size(), 6u);
  EXPECT_EQ(model->geometry.volumes.size(), 1u);
  EXPECT_EQ(model->geometry.count_curves(CurveKind::sharp), 12u);
  expect_consistent(*model);
  EXPECT_NEAR(model->mesh.total_volume(), 1.0, 1e-6);
}

TEST(SharedModels, MshRoundTripKeepsTheEntities) {
  // A gmsh .msh written from the cube keeps its 6 surfaces and 12 curves.
  dualblock::testing::TempDir dir;
  const auto geo = dir.write("cube.geo",
                             "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,2,3};\nMesh.MeshSizeMax = 0.5;\n"
                             "Mesh 3;\nMesh.MshFileVersion = 4.1;\nSave \"cube41.msh\";\n"
                             "Mesh.MshFileVersion = 2.2;\nSave \"cube22.msh\";\n");
  // gmsh writes the .msh files as a side effect of reading the script, in the current folder.
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  // The script saves files: a .geo may do that only when trusted.
  LoadOptions trusted;
  trusted.trust_geo = true;
  auto from_script = load_model(geo, trusted);
  std::filesystem::current_path(cwd);
  ASSERT_TRUE(from_script.ok()) << from_script.error().message;
  for (const char* name : {"cube41.msh", "cube22.msh"}) {
    auto model = load_model(dir.path() / name);
    ASSERT_TRUE(model.ok()) << name << ": " << model.error().message;
    EXPECT_EQ(model->geometry.source, "msh") << name;
    EXPECT_EQ(model->geometry.surfaces.size(), 6u) << name;
    EXPECT_EQ(model->geometry.curves.size(), 12u) << name;
    EXPECT_EQ(model->geometry.vertices.size(), 8u) << name;
    EXPECT_EQ(model->geometry.cad, nullptr);
    EXPECT_NEAR(model->mesh.total_volume(), 6.0, 1e-9) << name;
    expect_consistent(*model);
  }
}

TEST(SharedModels, BadCadGivesAClearError) {
  dualblock::testing::TempDir dir;
  const auto bad = dir.write("broken.step", "ISO-10303-21;\nHEADER;\nthis is not STEP\n");
  auto model = load_model(bad);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find("broken.step"), std::string::npos) << model.error().message;
  const auto geo = dir.write("broken.geo", "Point(1) = {0,0,0;\n");
  auto model2 = load_model(geo);
  ASSERT_FALSE(model2.ok());
  EXPECT_NE(model2.error().message.find("broken.geo"), std::string::npos) << model2.error().message;
  auto missing = load_model(dir.path() / "nothing.step");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("no such file"), std::string::npos);
  auto directory = load_model(dir.path());
  ASSERT_FALSE(directory.ok());
  auto unknown = load_model(dir.write("part.xyz", "1 2 3\n"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("unknown model format"), std::string::npos);
  const auto surface_only = dir.write("square.geo", "SetFactory(\"OpenCASCADE\");\nRectangle(1) = {0,0,0,1,1};\n");
  auto flat = load_model(surface_only);
  ASSERT_FALSE(flat.ok());
  EXPECT_NE(flat.error().message.find("no volume"), std::string::npos) << flat.error().message;
}

}  // namespace
