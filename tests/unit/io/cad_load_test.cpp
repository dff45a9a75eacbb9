// Loading CAD robustly: defects found and healed, slivers judged by their shape, flat tets named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "dualblock/io/gmsh_generate_child.h"
#include "dualblock/io/load_model.h"
#include "dualblock/session/report.h"
#include "support/temp_dir.h"

using namespace dualblock;

namespace {

const std::filesystem::path kModels = std::filesystem::path(DUALBLOCK_TEST_DATA_DIR) / "models";

std::size_t count_kind(const std::vector<CadDefect>& defects, const std::string& kind) {
  std::size_t n = 0;
  for (const CadDefect& d : defects) n += d.kind == kind;
  return n;
}

// tiny_step: a 30 x 30 x 8 L plate whose outline steps by 1e-4 at (10, 10).
void expect_tiny_step_defects(const Model& model) {
  const auto& defects = model.info.cad_defects;
  EXPECT_EQ(count_kind(defects, "coincident_vertices"), 2u);
  EXPECT_EQ(count_kind(defects, "tiny_curve"), 2u);
  EXPECT_EQ(count_kind(defects, "tiny_surface"), 1u);
  for (const CadDefect& d : defects) {
    EXPECT_NEAR(d.at[0], 10.0, 1e-3) << d.kind;
    EXPECT_NEAR(d.at[1], 10.0, 1e-3) << d.kind;
    if (d.kind == "coincident_vertices") {
      ASSERT_EQ(d.ids.size(), 2u);
      ASSERT_EQ(d.tags.size(), 2u);
      EXPECT_NEAR(d.size, 1e-4, 1e-9);
    }
    if (d.kind == "tiny_curve") EXPECT_NEAR(d.size, 1e-4, 1e-9);
    if (d.kind == "tiny_surface") EXPECT_NEAR(d.size, 8e-4, 1e-8);
  }
  EXPECT_NEAR(model.info.cad_defect_threshold, 1e-3 * std::sqrt(30.0 * 30 + 30 * 30 + 8 * 8), 1e-9);
}

}  // namespace

TEST(CadLoad, CoincidentVerticesTinyCurvesAndFacesAreReportedAndHealed) {
  for (const char* name : {"tiny_step.step", "tiny_step.geo"}) {
    LoadOptions options;
    options.target_tets = 4000;
    auto model = load_model(kModels / name, options);
    ASSERT_TRUE(model.ok()) << model.error().message;
    expect_tiny_step_defects(*model);
    // OCC's small-face fix removed the step: the plain L plate (8 faces, 12 vertices) remains.
    EXPECT_TRUE(model->info.cad_heal.tried) << name;
    EXPECT_TRUE(model->info.cad_heal.applied) << name << ": " << model->info.cad_heal.message;
    EXPECT_EQ(model->info.cad_heal.defects_after, 0u) << name;
    EXPECT_EQ(model->geometry.surfaces.size(), 8u) << name;
    EXPECT_EQ(model->geometry.vertices.size(), 12u) << name;
    EXPECT_NEAR(model->mesh.total_volume(), 30.0 * 30 * 8 - 20.0 * 20 * 8, 1e-2) << name;
    EXPECT_GT(model->info.min_tet_shape, 0.05) << name;
    // The report keys the UI and `info` read.
    const auto report = model_report(*model);
    ASSERT_EQ(report.at("cad").at("defects").size(), 5u);
    EXPECT_EQ(report.at("cad").at("defects")[0].at("kind"), "coincident_vertices");
    EXPECT_EQ(report.at("cad").at("defects")[0].at("at").size(), 3u);
    EXPECT_EQ(report.at("cad").at("healing").at("applied"), true);
    EXPECT_NE(format_model_report(report).find("vertices"), std::string::npos);
  }
}

TEST(CadLoad, UnhealedDefectsStillLoad) {
  LoadOptions options;
  options.target_tets = 4000;
  options.heal = false;
  auto model = load_model(kModels / "tiny_step.step", options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  expect_tiny_step_defects(*model);
  EXPECT_FALSE(model->info.cad_heal.tried);
  EXPECT_EQ(model->geometry.surfaces.size(), 9u);
  EXPECT_GT(model->info.min_tet_shape, 0.0);
}

TEST(CadLoad, SoundPartHasNoDefects) {
  LoadOptions options;
  options.target_tets = 2000;
  auto model = load_model(kModels / "l_block.geo", options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_TRUE(model->info.cad_defects.empty());
  EXPECT_FALSE(model->info.cad_heal.tried);
  ASSERT_TRUE(model->info.gmsh.has_value());
  EXPECT_EQ(model->info.gmsh->optimise, "gmsh");
  EXPECT_FALSE(model->info.gmsh->extra);  // no flat tet: no extra pass
}

// A flat tet that survives both optimisers is an error naming where it is, the CAD entities its
// nodes lie on, the defects near it, and what to try; the extra optimisation ran first. (A flatness bar above every tet's shape
// makes gmsh's own mesh fail it.)
TEST(CadLoad, SurvivingFlatTetIsNamedWithItsEntitiesAndDefects) {
  LoadOptions options;
  options.target_tets = 3000;
  options.heal = false;
  options.mesh.flat_shape = 2.0;  // every tet is "flat"
  auto model = load_model(kModels / "tiny_step.step", options);
  ASSERT_FALSE(model.ok());
  const std::string& msg = model.error().message;
  EXPECT_NE(msg.find("tiny_step.step: "), std::string::npos) << msg;
  EXPECT_NE(msg.find("flat (volume zero relative to the edges) after gmsh's and the extra optimisation"), std::string::npos) << msg;
  EXPECT_NE(msg.find("the flattest, tet "), std::string::npos) << msg;
  EXPECT_NE(msg.find("curve 11 (CAD tag 12)"), std::string::npos) << msg;  // at the step
  EXPECT_NE(msg.find("(CAD tag "), std::string::npos) << msg;
  EXPECT_NE(msg.find("try another size"), std::string::npos) << msg;

  options.optimise = TetOptimiser::none;
  model = load_model(kModels / "tiny_step.step", options);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find("--optimise extra"), std::string::npos) << model.error().message;
}

// cone_joins: a cylinder between a cone 31 degrees off it (below) and one 29 degrees off (above),
// curved on both sides of each join. The CAD's normals give the same angles and tags at any size.
TEST(CadLoad, CurveAnglesComeFromTheCadAndDoNotChangeWithTheMeshSize) {
  std::vector<std::vector<std::string>> kinds;
  for (std::size_t tets : {2000u, 6000u, 15000u}) {
    LoadOptions options;
    options.target_tets = tets;
    options.features.exact_angles = true;
    auto model = load_model(kModels / "cone_joins.geo", options);
    ASSERT_TRUE(model.ok()) << model.error().message;
    std::vector<std::string> k;
    std::vector<double> joins;
    for (const GeomCurve& c : model->geometry.curves) {
      k.push_back(to_string(c.kind));
      if (c.kind == CurveKind::seam) continue;
      EXPECT_TRUE(c.dihedral_from_cad);
      EXPECT_NEAR(c.max_dihedral_deg, c.mean_dihedral_deg, 1e-9);  // constant along a circle
      joins.push_back(c.mean_dihedral_deg);
    }
    std::sort(joins.begin(), joins.end());
    ASSERT_EQ(joins.size(), 4u) << tets;
    EXPECT_NEAR(joins[0], 29.0, 1e-6);  // cylinder / upper cone: smooth below 30
    EXPECT_NEAR(joins[1], 31.0, 1e-6);  // cylinder / lower cone: sharp
    EXPECT_NEAR(joins[2], 59.0, 1e-6);  // upper cone / top disc
    EXPECT_NEAR(joins[3], 61.0, 1e-6);  // lower cone / bottom disc
    EXPECT_EQ(model->geometry.count_curves(CurveKind::smooth), 1u) << tets;
    EXPECT_EQ(model->geometry.count_curves(CurveKind::sharp), 3u) << tets;
    kinds.push_back(k);
  }
  EXPECT_EQ(kinds[0], kinds[1]);
  EXPECT_EQ(kinds[0], kinds[2]);
}

// A .geo on gmsh's built-in kernel has no OCC lengths or areas: the scan measures curves by
// sampling and surfaces by their box, and its OCC queries' logged errors do not fail the load.
TEST(CadLoad, BuiltInKernelGeoIsScannedToo) {
  dualblock::testing::TempDir dir;
  dir.write("box.geo", "Point(1) = {0, 0, 0};\nExtrude {1, 0, 0} { Point{1}; }\nExtrude {0, 1, 0} { Curve{1}; }\n"
                       "Extrude {0, 0, 1} { Surface{5}; }\n");
  const auto path = dir.path() / "box.geo";
  LoadOptions options;
  options.target_tets = 2000;
  auto model = load_model(path, options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_TRUE(model->info.cad_defects.empty());
  EXPECT_EQ(model->geometry.surfaces.size(), 6u);
  EXPECT_EQ(model->geometry.count_curves(CurveKind::sharp), 12u);
}

// A thin plate: the size from its volume would put 76k triangles on its surfaces for 1000 tets (a
// 100 x 0.001 x 100 plate at 3000 tets meshed for over 5 minutes); the size is raised and said so.
// A 1-thick wall between a hole and the box's side: at 10k tets (size 3.5) it is a third of an edge
// thick; the load meshes it again at a third of its thickness there, and then it is about 2 edges across.
TEST(CadLoad, AThinWallIsMeshedAgainWithTetsAcrossIt) {
  dualblock::testing::TempDir dir;
  const auto geo = dir.write("wall.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 100, 50, 20};\n"
                                         "Cylinder(2) = {30, 11, -1, 0, 0, 22, 10};\n"
                                         "BooleanDifference{ Volume{1}; Delete; }{ Volume{2}; Delete; }\n");
  LoadOptions options;
  options.target_tets = 10000;
  auto model = load_model(geo, options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  ASSERT_TRUE(model->info.gmsh);
  const double size = model->info.gmsh->thin_wall_size;
  EXPECT_GT(size, 0.9 / 3);
  EXPECT_LT(size, 1.1 / 3);
  ASSERT_EQ(model->info.warnings.size(), 1u);
  EXPECT_NE(model->info.warnings[0].find("meshed again with size"), std::string::npos) << model->info.warnings[0];
  const WallInfo& walls = model->info.walls;
  ASSERT_TRUE(walls.thinnest && walls.fewest_edges);
  EXPECT_GT(walls.thinnest->thickness, 0.95);
  EXPECT_LT(walls.thinnest->thickness, 1.1);
  EXPECT_LT(walls.thin_area_fraction, kThinWallWarnFraction);
  EXPECT_GT(walls.fewest_edges->edges_across, 1.5);
  // Off, the wall stays a third of an edge thick, and the load says so.
  options.refine_thin_walls = false;
  auto coarse = load_model(geo, options);
  ASSERT_TRUE(coarse.ok()) << coarse.error().message;
  EXPECT_EQ(coarse->info.gmsh->thin_wall_size, 0.0);
  EXPECT_GT(coarse->info.walls.thin_area_fraction, kThinWallWarnFraction);
  EXPECT_LT(coarse->info.walls.fewest_edges->edges_across, 1.0);
  ASSERT_EQ(coarse->info.warnings.size(), 1u);
  EXPECT_NE(coarse->info.warnings[0].find("no sheet fits between their surfaces"), std::string::npos) << coarse->info.warnings[0];
  EXPECT_LT(coarse->mesh.num_tets(), model->mesh.num_tets() / 2);
}

TEST(CadLoad, AThinPartGetsASizeItsSurfacesCanTake) {
  dualblock::testing::TempDir dir;
  const auto geo = dir.write("plate.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 10, 0.001, 10};\n");
  LoadOptions options;
  options.target_tets = 1000;
  auto model = load_model(geo, options);
  ASSERT_TRUE(model.ok()) << model.error().message;
  // The size, then the walls: meshing them 3 edges across would add far more than 4x the tets (so
  // not done), and they stay under 2 edges across.
  ASSERT_EQ(model->info.warnings.size(), 3u);
  EXPECT_EQ(model->info.warnings[1].rfind("walls under 2 edge lengths thick cover", 0), 0u) << model->info.warnings[1];
  EXPECT_NE(model->info.warnings[1].find("so they are kept as they are"), std::string::npos) << model->info.warnings[1];
  EXPECT_EQ(model->info.warnings[2].rfind("walls under 2 edge lengths thick cover", 0), 0u) << model->info.warnings[2];
  EXPECT_NE(model->info.warnings[2].find("no sheet fits between their surfaces"), std::string::npos) << model->info.warnings[2];
  ASSERT_TRUE(model->info.walls.thinnest);
  EXPECT_NEAR(model->info.walls.thinnest->thickness, 0.001, 1e-9);
  EXPECT_GT(model->info.walls.thin_area_fraction, 0.9);
  EXPECT_EQ(model->info.warnings[0].rfind("the part is thin for 1000 tets: the size 0.0777 from its volume", 0), 0u)
      << model->info.warnings[0];
  EXPECT_NE(model->info.warnings[0].find("the size is raised to 0.152"), std::string::npos) << model->info.warnings[0];
  // 20 triangles per tet asked for, at most, on the surfaces (200 units^2).
  EXPECT_LE(model->mesh.num_boundary_faces(), 25000u);
}

// gmsh meshes in a child process: the same mesh as in this one, progress from gmsh's lines, and a
// cancel (a progress callback that throws) stops it at once.
TEST(CadLoad, MeshingInAChildGivesTheSameMeshWithProgressAndStopsAtACancel) {
  dualblock::testing::TempDir dir;
  const auto geo = dir.write("holed.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 40, 30, 20};\n"
                                          "Cylinder(2) = {20, 15, -1, 0, 0, 22, 6};\n"
                                          "BooleanDifference{ Volume{1}; Delete; }{ Volume{2}; Delete; }\n");
  LoadOptions options;
  options.target_tets = 20000;
  std::vector<double> fractions;
  Callbacks callbacks;
  callbacks.progress = [&](const std::string& step, double f) {
    if (step == "mesh") fractions.push_back(f);
  };
  auto child = load_model(geo, options, callbacks);
  ASSERT_TRUE(child.ok()) << child.error().message;
  options.mesh_in_child = false;
  auto here = load_model(geo, options);
  ASSERT_TRUE(here.ok()) << here.error().message;
  ASSERT_EQ(child->mesh.num_vertices(), here->mesh.num_vertices());
  ASSERT_EQ(child->mesh.num_tets(), here->mesh.num_tets());
  for (std::size_t v = 0; v < here->mesh.num_vertices(); ++v)
    ASSERT_EQ(child->mesh.point(VertexId(v)), here->mesh.point(VertexId(v))) << v;
  for (std::size_t t = 0; t < here->mesh.num_tets(); ++t)
    ASSERT_EQ(child->mesh.tet_vertices(TetId(t)), here->mesh.tet_vertices(TetId(t))) << t;
  EXPECT_EQ(child->geometry.surfaces.size(), here->geometry.surfaces.size());
  EXPECT_EQ(child->geometry.face_surface, here->geometry.face_surface);
  ASSERT_GE(fractions.size(), 2u);
  EXPECT_EQ(fractions.front(), 0.0);
  EXPECT_EQ(fractions.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  // Cancelled once the surfaces are meshed: an error, no model.
  options.mesh_in_child = true;
  options.target_tets = 400000;
  struct Cancelled {};
  Callbacks cancel;
  cancel.progress = [](const std::string& step, double f) {
    if (step == "mesh" && f >= 0.3) throw Cancelled{};
  };
  auto stopped = load_model(geo, options, cancel);
  ASSERT_FALSE(stopped.ok());
}

TEST(CadLoad, GmshLinesGiveIncreasingMeshingProgress) {
  std::size_t surface_nodes = 0;
  double f = 0;
  f = generate_progress_from_line("Info    : Meshing 1D...", f, 5100, surface_nodes);
  EXPECT_EQ(f, 0.0);
  f = generate_progress_from_line("Info    : [ 50%] Meshing surface 3 (Plane, Frontal-Delaunay)", f, 5100, surface_nodes);
  EXPECT_DOUBLE_EQ(f, 0.16);
  EXPECT_LT(generate_progress_from_line("Info    : Done meshing 2D (Wall 1s, CPU 1s)", f, 5100, surface_nodes), 0);
  f = generate_progress_from_line("Info    : Tetrahedrizing 400 nodes...", f, 5100, surface_nodes);
  EXPECT_EQ(surface_nodes, 400u);
  f = generate_progress_from_line("Info    : It. 300 - 300 nodes created - worst tet radius 2.6 (nodes removed 0 0)", f,
                                  5100, surface_nodes);
  EXPECT_DOUBLE_EQ(f, 0.45 + 0.40 * 0.5);
  // A line of an earlier stage never moves it back.
  EXPECT_DOUBLE_EQ(generate_progress_from_line("Info    : Meshing 2D...", f, 5100, surface_nodes), f);
}
