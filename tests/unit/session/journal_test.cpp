#include <gtest/gtest.h>

#include "dualblock/session/journal.h"
#include "dualblock/session/session.h"
#include "support/temp_dir.h"

using namespace dualblock;
using nlohmann::json;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Journal, ValidatesCommandsAndFields) {
  EXPECT_TRUE(validate_command(json{{"cmd", "load"}, {"path", "a.step"}}).ok());
  EXPECT_TRUE(validate_command(json{{"cmd", "load"}, {"path", "a.step"}, {"tets", 1000}}).ok());
  EXPECT_TRUE(validate_command(json{{"cmd", "load"}, {"path", "a.step"}, {"size", 0.5}}).ok());

  auto unknown = validate_command(json{{"cmd", "fly"}});
  ASSERT_FALSE(unknown.ok());
  EXPECT_TRUE(contains(unknown.error().message, "unknown command 'fly'"));
  auto field = validate_command(json{{"cmd", "load"}, {"path", "a"}, {"tet", 5}});
  ASSERT_FALSE(field.ok());
  EXPECT_TRUE(contains(field.error().message, "unknown field 'tet'"));
  auto type = validate_command(json{{"cmd", "load"}, {"path", 3}});
  ASSERT_FALSE(type.ok());
  EXPECT_TRUE(contains(type.error().message, "'path' must be a string"));
  auto negative = validate_command(json{{"cmd", "load"}, {"path", "a"}, {"tets", -4}});
  ASSERT_FALSE(negative.ok());
  EXPECT_TRUE(contains(negative.error().message, "positive integer"));
  auto fractional = validate_command(json{{"cmd", "load"}, {"path", "a"}, {"tets", 2.5}});
  EXPECT_FALSE(fractional.ok());
  auto missing = validate_command(json{{"cmd", "load"}});
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(contains(missing.error().message, "missing field 'path'"));
  auto both = validate_command(json{{"cmd", "load"}, {"path", "a"}, {"tets", 5}, {"size", 1.0}});
  EXPECT_FALSE(both.ok());
  EXPECT_TRUE(validate_command(json{{"cmd", "boundary_sheet"}, {"at", {0, 0, 0}}, {"surfaces", {3, 4}}, {"offset", 2.5}}).ok());
  auto surfaces = validate_command(json{{"cmd", "boundary_sheet"}, {"at", {0, 0, 0}}, {"surfaces", {3, -1}}});
  ASSERT_FALSE(surfaces.ok());
  EXPECT_TRUE(contains(surfaces.error().message, "'surfaces' must be a list of non-negative integers"))
      << surfaces.error().message;
  EXPECT_FALSE(validate_command(json{{"cmd", "boundary_sheet"}, {"at", {0, 0, 0}}, {"offset", 0}}).ok());
  EXPECT_TRUE(validate_command(json{{"cmd", "plane_sheet"}, {"at", {0, 0, 0}}, {"normal", {1, 0, 0}}}).ok());
  auto no_normal = validate_command(json{{"cmd", "plane_sheet"}, {"at", {0, 0, 0}}});
  ASSERT_FALSE(no_normal.ok());
  EXPECT_TRUE(contains(no_normal.error().message, "missing field 'normal'")) << no_normal.error().message;
  EXPECT_FALSE(validate_command(json::array({1, 2})).ok());
  EXPECT_FALSE(validate_command(json{{"path", "a"}}).ok());
}

TEST(Journal, ParsesLinesSkippingBlanksAndComments) {
  auto entries = parse_journal("# a comment\n\n{\"cmd\":\"load\",\"path\":\"a.geo\"}\n  \n{\"cmd\":\"load\",\"path\":\"b.geo\",\"tets\":10}\n", "j.jsonl");
  ASSERT_TRUE(entries.ok()) << entries.error().message;
  ASSERT_EQ(entries->size(), 2u);
  EXPECT_EQ((*entries)[0].line, 3u);
  EXPECT_EQ((*entries)[1].line, 5u);
  EXPECT_EQ((*entries)[1].command.at("tets"), 10);
}

TEST(Journal, ErrorsNameTheLine) {
  auto bad_json = parse_journal("{\"cmd\":\"load\",\"path\":\"a.geo\"}\n{\"cmd\":\"load\",\n", "j.jsonl");
  ASSERT_FALSE(bad_json.ok());
  EXPECT_TRUE(contains(bad_json.error().message, "j.jsonl:2: not valid JSON")) << bad_json.error().message;
  auto bad_field = parse_journal("\n\n{\"cmd\":\"load\",\"paht\":\"a.geo\"}\n", "j.jsonl");
  ASSERT_FALSE(bad_field.ok());
  EXPECT_TRUE(contains(bad_field.error().message, "j.jsonl:3: 'load': unknown field 'paht'")) << bad_field.error().message;
}

TEST(Journal, RunStopsAtTheFirstFailureKeepingWhatRan) {
  dualblock::testing::TempDir dir;
  dir.write("cube.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n");
  const auto journal = dir.write("j.jsonl",
                                 "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":2000}\n"
                                 "{\"cmd\":\"load\",\"path\":\"missing.step\"}\n"
                                 "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":9000}\n");
  Session session;
  const JournalRunResult result = run_journal(session, journal);
  ASSERT_FALSE(result.status.ok());
  EXPECT_EQ(result.failed_line, 2u);
  EXPECT_EQ(result.commands_run, 1u);
  EXPECT_TRUE(contains(result.status.error().message, "j.jsonl:2:")) << result.status.error().message;
  EXPECT_TRUE(contains(result.status.error().message, "missing.step: no such file"));
  // The first load stays; the third never ran.
  ASSERT_NE(session.model(), nullptr);
  const std::size_t tets = session.report().at("mesh").at("tets").get<std::size_t>();
  EXPECT_GT(tets, 1000u);
  EXPECT_LT(tets, 4000u);
}

TEST(Journal, PathsAreRelativeToTheJournal) {
  dualblock::testing::TempDir dir;
  std::filesystem::create_directories(dir.path() / "sub");
  dir.write("sub/cube.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,2,1,1};\n");
  const auto journal = dir.write("sub/j.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1500}\n");
  Session session;
  const JournalRunResult result = run_journal(session, journal);
  ASSERT_TRUE(result.status.ok()) << result.status.error().message;
  const json report = session.report();
  EXPECT_NEAR(report.at("volume").get<double>(), 2.0, 1e-9);
  EXPECT_EQ(report.at("geometry").at("surfaces"), 6);
  EXPECT_EQ(report.at("geometry").at("sharp_curves"), 12);
  EXPECT_EQ(report.at("frames_present"), false);
  ASSERT_EQ(report.at("bbox").size(), 6u);
  EXPECT_NEAR(report.at("bbox")[3].get<double>(), 2.0, 1e-12);
  for (const char* key : {"vertices", "tets", "boundary_faces", "flipped_tets"}) EXPECT_TRUE(report.at("mesh").contains(key)) << key;
  for (const char* key : {"on_vertex", "on_curve", "on_surface", "interior"})
    EXPECT_TRUE(report.at("classification").contains(key)) << key;
  for (const char* key : {"load", "mesh"}) EXPECT_TRUE(report.at("timings_s").contains(key)) << key;
  for (const char* key : {"version", "algorithm3d", "threads"}) EXPECT_TRUE(report.at("gmsh").contains(key)) << key;
}

TEST(Session, FailedLoadKeepsThePreviousModel) {
  dualblock::testing::TempDir dir;
  dir.write("cube.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n");
  Session session;
  ASSERT_TRUE(session.execute(json{{"cmd", "load"}, {"path", "cube.geo"}, {"tets", 1000}}, dir.path()).ok());
  const json before = session.report();
  auto failed = session.execute(json{{"cmd", "load"}, {"path", "nope.vtk"}}, dir.path());
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(session.report(), before);
}

}  // namespace
