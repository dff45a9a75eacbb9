// The CLI's exit codes and messages, run as a user would.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "support/temp_dir.h"

namespace {

struct CliRun {
  int code;
  std::string output;  // stdout and stderr
};

CliRun run_cli(const std::string& args, bool quiet = true) {
  const std::string command = std::string(DUALBLOCK_CLI) + (quiet ? " --quiet " : " ") + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Cli, UsageErrorsExitWith2) {
  EXPECT_EQ(run_cli("").code, 2);
  EXPECT_EQ(run_cli("frobnicate").code, 2);
  EXPECT_EQ(run_cli("info").code, 2);
  EXPECT_EQ(run_cli("info a.step --tets -3").code, 2);
  EXPECT_EQ(run_cli("info a.step --tets 10 --size 1").code, 2);
}

TEST(Cli, InputErrorsExitWith3AndNameTheFile) {
  dualblock::testing::TempDir dir;
  const CliRun missing = run_cli("info " + (dir.path() / "missing.step").string());
  EXPECT_EQ(missing.code, 3);
  EXPECT_TRUE(contains(missing.output, "missing.step: no such file")) << missing.output;
  const auto vtk = dir.write("bad.vtk", "# vtk DataFile Version 3.0\ntitle\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0\n");
  const CliRun truncated = run_cli("info " + vtk.string());
  EXPECT_EQ(truncated.code, 3);
  EXPECT_TRUE(contains(truncated.output, "bad.vtk:")) << truncated.output;
  const CliRun directory = run_cli("info " + dir.path().string());
  EXPECT_EQ(directory.code, 3);
}

TEST(Cli, InfoPrintsTheReport) {
  const CliRun text = run_cli("info " + dualblock::testing::shared_model("hexme/s01o_cube.geo").string() + " --tets 3000");
  ASSERT_EQ(text.code, 0) << text.output;
  EXPECT_TRUE(contains(text.output, "12 curves (12 sharp, 0 smooth, 0 seam), 6 surfaces, 1 volumes")) << text.output;
  const CliRun json = run_cli("info " + dualblock::testing::shared_model("hexme/s01o_cube.geo").string() + " --tets 3000 --json");
  ASSERT_EQ(json.code, 0) << json.output;
  const auto report = nlohmann::json::parse(json.output);
  EXPECT_EQ(report.at("geometry").at("vertices"), 8);
  EXPECT_EQ(report.at("geometry").at("surfaces"), 6);
  EXPECT_EQ(report.at("classification").at("on_vertex"), 8);
}

// scan: a pick at the cube's centre traced at 7 offsets along its axis; the cube's field has no
// singular line, so every one closes.
TEST(Cli, ScanPrintsAStripOfOffsets) {
  const std::string cube = dualblock::testing::shared_model("hexme/s01o_cube.geo").string();
  const CliRun text = run_cli("scan " + cube + " --tets 3000 --at -0.2555,0.557,0.9846 --dir 1,0,0 --range 0.3 --step 0.1");
  ASSERT_EQ(text.code, 0) << text.output;
  EXPECT_TRUE(contains(text.output, "step 0.1: 7 of 7 offsets close")) << text.output;
  EXPECT_TRUE(contains(text.output, "-0.3 [+++++++] 0.3")) << text.output;
  const CliRun json = run_cli("scan " + cube + " --tets 3000 --at -0.2555,0.557,0.9846 --dir 1,0,0 --range 0.3 --step 0.1 --json");
  ASSERT_EQ(json.code, 0) << json.output;
  const auto scan = nlohmann::json::parse(json.output).at("scans").at(0);
  ASSERT_EQ(scan.at("offsets").size(), 7u);
  EXPECT_EQ(scan.at("closed"), 7);
  EXPECT_DOUBLE_EQ(scan.at("nearest_closed").get<double>(), 0.0);
  EXPECT_EQ(run_cli("scan " + cube + " --at 0,0,0 --dir 1,0,0").code, 2);  // no --range
  EXPECT_EQ(run_cli("scan " + cube + " --at 0,0 --dir 1,0,0 --range 1").code, 2);
}

TEST(Cli, InfoListsTheGeometricEntities) {
  dualblock::testing::TempDir dir;
  dir.write("cube.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,2,1,1};\n");
  const CliRun run = run_cli("info " + (dir.path() / "cube.geo").string() + " --tets 2000 --entities --json");
  ASSERT_EQ(run.code, 0) << run.output;
  const auto report = nlohmann::json::parse(run.output);
  const auto& e = report.at("entities");
  ASSERT_EQ(e.at("vertices").size(), 8u);
  ASSERT_EQ(e.at("curves").size(), 12u);
  ASSERT_EQ(e.at("surfaces").size(), 6u);
  double area = 0, length = 0;
  for (const auto& v : e.at("vertices")) {
    EXPECT_TRUE(v.at("corner").get<bool>());
    for (int k = 0; k < 3; ++k) {
      const double x = v.at("at")[k];
      EXPECT_TRUE(x == 0 || x == 1 || x == 2) << x;
    }
  }
  for (const auto& c : e.at("curves")) length += c.at("length").get<double>();
  for (const auto& s : e.at("surfaces")) area += s.at("area").get<double>();
  EXPECT_NEAR(length, 4 * (2 + 1 + 1), 1e-9);
  EXPECT_NEAR(area, 2 * (2 + 2 + 1), 1e-9);
}

TEST(Cli, ServeRefusesAJournalItCannotOwn) {
  dualblock::testing::TempDir dir;
  const auto taken = dir.write("taken.jsonl", "{\"cmd\":\"undo\"}\n");
  const CliRun exists = run_cli("serve --port 0 --dir " + dir.path().string() + " --journal " + taken.string());
  EXPECT_EQ(exists.code, 2);
  EXPECT_TRUE(contains(exists.output, "taken.jsonl: the journal exists")) << exists.output;
  const CliRun unwritable =
      run_cli("serve --port 0 --dir " + dir.path().string() + " --journal " + (dir.path() / "no" / "j.jsonl").string());
  EXPECT_EQ(unwritable.code, 3);
  EXPECT_TRUE(contains(unwritable.output, "j.jsonl: cannot write")) << unwritable.output;
  std::ifstream in(taken);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{\"cmd\":\"undo\"}\n");  // untouched
}

TEST(Cli, RunReportsTheFailingLine) {
  dualblock::testing::TempDir dir;
  dir.write("cube.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n");
  const auto journal = dir.write("j.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1000}\n{\"cmd\":\"lod\"}\n");
  const CliRun run = run_cli("run " + journal.string() + " --out " + (dir.path() / "out").string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "j.jsonl:2: unknown command 'lod'")) << run.output;
  // The report of what ran before the failure is written.
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "report.json"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "report.json.tmp"));
  // With --json the report of what ran is printed as well.
  const CliRun json_run = run_cli("run " + journal.string() + " --json");
  EXPECT_EQ(json_run.code, 3);
  EXPECT_TRUE(contains(json_run.output, "\"tets\"")) << json_run.output;
  EXPECT_TRUE(contains(json_run.output, "j.jsonl:2: unknown command 'lod'")) << json_run.output;
}

// Only stdout (what a script reading --json gets), and the exit code.
CliRun run_cli_stdout(const std::string& args) {
  const std::string command = std::string(DUALBLOCK_CLI) + " --quiet " + args + " 2>/dev/null";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

// `suggest --json` on a journal that fails prints the report with the error, as `run --json` does.
TEST(Cli, SuggestJsonReportsTheFailingLine) {
  dualblock::testing::TempDir dir;
  const auto journal = dir.write("j.jsonl", "{\"cmd\":\"load\",\"path\":\"nope.step\"}\n");
  const CliRun run = run_cli_stdout("suggest " + journal.string() + " --json");
  EXPECT_EQ(run.code, 3);
  const nlohmann::json report = nlohmann::json::parse(run.output);
  EXPECT_EQ(report.at("error").at("line"), 1);
  EXPECT_EQ(report.at("error").at("command").at("cmd"), "load");
  EXPECT_TRUE(contains(report.at("error").at("message").get<std::string>(), "nope.step: no such file"));
}

// `run --tets N` / `--tets-scale F` replay a journal on another mesh of its model.
TEST(Cli, RunMeshesAtTheTetsAskedInsteadOfTheJournals) {
  dualblock::testing::TempDir dir;
  dir.write("cube.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n");
  const auto journal = dir.write("j.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":2000}\n");
  const auto tets_of = [](const std::string& json_text) {
    return nlohmann::json::parse(json_text).at("mesh").at("tets").get<double>();
  };
  const CliRun plain = run_cli_stdout("run " + journal.string() + " --json");
  ASSERT_EQ(plain.code, 0) << plain.output;
  const CliRun scaled = run_cli_stdout("run " + journal.string() + " --json --tets-scale 4");
  ASSERT_EQ(scaled.code, 0) << scaled.output;
  const CliRun fixed = run_cli_stdout("run " + journal.string() + " --json --tets 500");
  ASSERT_EQ(fixed.code, 0) << fixed.output;
  const double base = tets_of(plain.output);
  EXPECT_GT(tets_of(scaled.output), 3 * base);
  EXPECT_LT(tets_of(scaled.output), 5 * base);
  EXPECT_LT(tets_of(fixed.output), 0.5 * base);
  EXPECT_EQ(run_cli("run " + journal.string() + " --tets 10 --tets-scale 2").code, 2);
  EXPECT_EQ(run_cli("run " + journal.string() + " --tets-scale nan").code, 2);
  EXPECT_EQ(run_cli("run " + journal.string() + " --tets-scale 0").code, 2);
}

// A failed command is in the report itself: error {line, command, message}, printed and written.
TEST(Cli, RunJsonReportsTheError) {
  dualblock::testing::TempDir dir;
  dir.write("cube.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n");
  const auto journal = dir.write("j.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1000}\n\n{\"cmd\":\"blocks\"}\n");
  const CliRun run = run_cli_stdout("run " + journal.string() + " --json --out " + (dir.path() / "out").string());
  EXPECT_EQ(run.code, 3);
  const auto report = nlohmann::json::parse(run.output);
  ASSERT_TRUE(report.contains("error")) << run.output;
  EXPECT_EQ(report.at("error").at("line"), 3);
  EXPECT_EQ(report.at("error").at("command"), nlohmann::json({{"cmd", "blocks"}}));
  EXPECT_TRUE(contains(report.at("error").at("message").get<std::string>(), "no frame field")) << run.output;
  EXPECT_EQ(report.at("mesh").at("tets").get<int>() > 0, true);
  std::ifstream in(dir.path() / "out" / "report.json");
  EXPECT_EQ(nlohmann::json::parse(in).at("error"), report.at("error"));
  std::ifstream html(dir.path() / "out" / "report.html");
  const std::string page{std::istreambuf_iterator<char>(html), std::istreambuf_iterator<char>()};
  EXPECT_TRUE(contains(page, "failed at line 3")) << page.substr(0, 600);
  // A line that does not parse has no command.
  const auto bad = dir.write("bad.jsonl", "{\"cmd\":\"lod\"}\n");
  const auto bad_report = nlohmann::json::parse(run_cli_stdout("run " + bad.string() + " --json").output);
  EXPECT_EQ(bad_report.at("error").at("line"), 1);
  EXPECT_TRUE(bad_report.at("error").at("command").is_null());
  EXPECT_TRUE(contains(bad_report.at("error").at("message").get<std::string>(), "unknown command 'lod'"));
  // A journal that ran whole has no error key.
  const auto good = dir.write("good.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1000}\n");
  const CliRun ok = run_cli_stdout("run " + good.string() + " --json");
  EXPECT_EQ(ok.code, 0);
  EXPECT_FALSE(nlohmann::json::parse(ok.output).contains("error"));
}

// `run --out DIR` makes DIR before the journal runs, so its exports can go there on a first run; a
// folder nobody named is not made (a clear error), nor is an --out that cannot be a folder.
TEST(Cli, RunMakesTheOutFolderBeforeTheExports) {
  dualblock::testing::TempDir dir;
  dir.write("cube.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n");
  const auto journal = dir.write("j.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1000}\n"
                                            "{\"cmd\":\"export\",\"path\":\"results/sheets.vtk\"}\n");
  const CliRun run = run_cli("run " + journal.string() + " --out " + (dir.path() / "results").string());
  EXPECT_EQ(run.code, 0) << run.output;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "results" / "sheets.vtk"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "results" / "report.json"));
  const auto elsewhere = dir.write("k.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1000}\n"
                                              "{\"cmd\":\"export\",\"path\":\"nowhere/sheets.vtk\"}\n");
  const CliRun missing = run_cli("run " + elsewhere.string() + " --out " + (dir.path() / "results").string());
  EXPECT_EQ(missing.code, 3);
  EXPECT_TRUE(contains(missing.output, "k.jsonl:2: 'export'")) << missing.output;
  EXPECT_TRUE(contains(missing.output, "nowhere does not exist")) << missing.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "nowhere"));
  const CliRun file = run_cli("run " + journal.string() + " --out " + (dir.path() / "cube.geo").string());
  EXPECT_EQ(file.code, 3);
  EXPECT_TRUE(contains(file.output, "cannot create the folder")) << file.output;
}

TEST(Cli, DemoWritesItsReport) {
  dualblock::testing::TempDir dir;
  const CliRun run = run_cli("demo --out " + (dir.path() / "demo").string());
  ASSERT_EQ(run.code, 0) << run.output;
  std::ifstream in(dir.path() / "demo" / "report.json");
  const auto report = nlohmann::json::parse(in);
  EXPECT_EQ(report.at("geometry").at("volumes"), 1);
  EXPECT_EQ(report.at("geometry").at("seam_curves"), 1);  // the hole's cylinder
  EXPECT_EQ(report.at("geometry").at("surfaces"), 7);
  EXPECT_GT(report.at("mesh").at("tets").get<int>(), 15000);
  EXPECT_EQ(report.at("validity").at("valid"), true);
  EXPECT_EQ(report.at("blocks").at("count"), 4);
  EXPECT_EQ(report.at("hex").at("inverted"), 0);
  for (const char* name : {"demo.jsonl", "part.geo", "part.vtu", "part.msh", "part.cgns", "part.exo", "blocks.vtk",
                           "zones.vtk", "sheets.vtk", "report.json", "report.html"})
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "demo" / name)) << name;
  std::ifstream html(dir.path() / "demo" / "report.html");
  const std::string page{std::istreambuf_iterator<char>(html), std::istreambuf_iterator<char>()};
  EXPECT_TRUE(contains(page, "<svg")) << "the histogram is an inline SVG";
  // The pictures: every block boundary face and every boundary quad once, the singular lines in both views.
  EXPECT_TRUE(contains(page, "aria-label=\"block structure\""));
  EXPECT_TRUE(contains(page, "aria-label=\"hex mesh coloured by scaled Jacobian\""));
  const auto occurrences = [&](const std::string& part) {
    std::size_t n = 0;
    for (auto at = page.find(part); at != std::string::npos; at = page.find(part, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(occurrences("<polygon "), report.at("blocks").at("boundary_faces").get<std::size_t>() +
                                          report.at("hex").at("boundary_quads").get<std::size_t>());
  EXPECT_EQ(occurrences("class=\"singular\""), 2 * report.at("singularity").at("lines").get<std::size_t>());
  EXPECT_TRUE(contains(page, "valid</b>: 16 dual zones"));
  EXPECT_FALSE(contains(page, "<script"));  // self-contained, no script
  // The summary says where to look next.
  EXPECT_TRUE(contains(run.output, "report.html")) << run.output;
  EXPECT_TRUE(contains(run.output, "0 inverted")) << run.output;
}

TEST(Cli, ProgressIsPlainLinesWhenStderrIsNotATerminal) {
  dualblock::testing::TempDir dir;
  const CliRun run = run_cli("demo --out " + (dir.path() / "demo").string(), false);
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "frame 100%")) << run.output;
  EXPECT_FALSE(contains(run.output, "\r")) << "no carriage returns off a terminal";
  const CliRun quiet = run_cli("demo --out " + (dir.path() / "demo2").string());
  EXPECT_FALSE(contains(quiet.output, "frame 100%")) << quiet.output;
}

}  // namespace
