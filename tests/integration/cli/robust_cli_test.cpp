// Reliability and safety of the CLI, as an attacker or a careless user would try it: bad numbers,
// model scripts that run commands, files that are no files, full disks, torn journals, a serve that
// cannot start. Each case ends in a clear error (exit 2 or 3) or success, never a signal or a hang.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <netinet/in.h>
#include <arpa/inet.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using dualblock::testing::TempDir;

struct CliRun {
  int code;  // -1: ended by a signal
  std::string output;
  double seconds;
};

// `prefix` runs before the binary in the same shell (ulimit, trap).
CliRun run_cli(const std::string& args, const std::string& prefix = "") {
  const std::string command = prefix + " " + std::string(DUALBLOCK_CLI) + " --quiet " + args + " 2>&1";
  const auto start = std::chrono::steady_clock::now();
  FILE* pipe = ::popen(("timeout -s KILL 60 sh -c '" + command + "'").c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // timeout reports a signalled child as 128 + signal.
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return {code >= 128 ? -1 : code, output, seconds};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Hidden temporary files a writer leaves behind on failure (".NAME.RANDOM.tmp", "*.tmpdir", "*.tmp").
int leftovers(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp") != std::string::npos) ++n;
  }
  return n;
}

constexpr const char* kCube = "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n";

// Row 13: numbers CLI11 would let through are usage errors.
TEST(CliRobust, BadNumbersAreUsageErrors) {
  TempDir dir;
  const auto model = dir.write("cube.geo", kCube).string();
  for (const std::string args : {"info " + model + " --size nan", "info " + model + " --size inf",
                                 "frame " + model + " --tau nan", "info " + model + " --tets 99999999999999999999999",
                                 "info " + model + " --tets 4294967297", "info " + model + " --feature-angle nan",
                                 "info " + model + " --smooth-angle nan", "info " + model + " --geo-time-limit nan"}) {
    const CliRun run = run_cli(args);
    EXPECT_EQ(run.code, 2) << args << "\n" << run.output;
  }
  // A size far too small for the part: refused with the count it would give, not silently clamped.
  const CliRun tiny = run_cli("info " + model + " --size 1e-300");
  EXPECT_EQ(tiny.code, 3) << tiny.output;
  EXPECT_TRUE(contains(tiny.output, "over the limit of 5000000 tets")) << tiny.output;
}

// Rows 4, 5, 13: counts and ids in journals are 64-bit and bounded.
TEST(CliRobust, JournalNumbersAreBounded) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  const auto journal = dir.write("j.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":4294967297}\n");
  CliRun run = run_cli("run " + journal.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "j.jsonl:1: 'load': field 'tets' must be at most 5000000, got 4294967297")) << run.output;
  EXPECT_LT(run.seconds, 10);
  const auto size = dir.write("s.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"size\":1e-300}\n");
  run = run_cli("run " + size.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "over the limit")) << run.output;
  const auto cells = dir.write("c.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1000}\n{\"cmd\":\"hex\",\"cells\":4294967297}\n");
  run = run_cli("run " + cells.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "c.jsonl:2: 'hex': field 'cells' must be at most 1000")) << run.output;
  const auto id = dir.write("i.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1000}\n{\"cmd\":\"frame\"}\n"
                                       "{\"cmd\":\"sheet\",\"at\":[0.5,0.5,0.5],\"dir\":[1,0,0]}\n"
                                       "{\"cmd\":\"remove_sheet\",\"id\":4294967297}\n");
  run = run_cli("run " + id.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "i.jsonl:4: 'remove_sheet': there is no sheet 4294967297 (sheets: 1)")) << run.output;
  const auto iterations = dir.write("f.jsonl", "{\"cmd\":\"frame\",\"iterations\":4294967297}\n");
  run = run_cli("run " + iterations.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "'frame': field 'iterations' must be at most 100000")) << run.output;
  // A command before 'load' names the missing model.
  const auto early = dir.write("e.jsonl", "{\"cmd\":\"check\"}\n");
  run = run_cli("run " + early.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "'check': no model is loaded")) << run.output;
}

// Rows 9, 11: a model script may not run commands or read outside its folder, unless trusted.
TEST(CliRobust, GeoScriptsMayNotRunCommands) {
  TempDir dir;
  const fs::path marker = dir.path() / "ran";
  const auto geo = dir.write("evil.geo", std::string(kCube) + "SystemCall \"touch " + marker.string() + "\";\n");
  CliRun run = run_cli("info " + geo.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "evil.geo:3: 'SystemCall' runs a shell command; refused")) << run.output;
  EXPECT_TRUE(contains(run.output, "--trust-geo")) << run.output;
  EXPECT_FALSE(fs::exists(marker));
  // The journal field and the flag both let a trusted file run.
  run = run_cli("info " + geo.string() + " --tets 1000 --trust-geo");
  EXPECT_EQ(run.code, 0) << run.output;
  EXPECT_TRUE(fs::exists(marker));
  fs::remove(marker);
  // A journal cannot trust its own model: the field needs the flag.
  const auto trusted = dir.write("t.jsonl", "{\"cmd\":\"load\",\"path\":\"evil.geo\",\"tets\":1000,\"trust_geo\":true}\n");
  run = run_cli("run " + trusted.string());
  EXPECT_EQ(run.code, 3) << run.output;
  EXPECT_TRUE(contains(run.output, "'trust_geo' is refused: pass --trust-geo")) << run.output;
  EXPECT_FALSE(fs::exists(marker));
  run = run_cli("run " + trusted.string() + " --trust-geo");
  EXPECT_EQ(run.code, 0) << run.output;
  EXPECT_TRUE(fs::exists(marker));

  // Include of a file outside the folder: refused before it is read, and nothing of it is shown.
  const auto include = dir.write("inc.geo", "Include \"/etc/passwd\";\n");
  run = run_cli("info " + include.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "inc.geo:1: 'Include' of a file outside the model's folder")) << run.output;
  EXPECT_FALSE(contains(run.output, "root")) << run.output;
  const auto dotdot = dir.write("up.geo", "Merge \"../x.step\";\n");
  EXPECT_EQ(run_cli("info " + dotdot.string()).code, 3);
  // Inside the folder it is fine, and the included file is checked too.
  dir.write("part.geo", kCube);
  const auto ok = dir.write("main.geo", "Include \"part.geo\";\n");
  run = run_cli("info " + ok.string() + " --tets 1000");
  EXPECT_EQ(run.code, 0) << run.output;
  dir.write("inner.geo", "Exit;\n");
  const auto nested = dir.write("outer.geo", "Include \"inner.geo\";\n");
  run = run_cli("info " + nested.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "inner.geo:1: 'Exit' ends the process")) << run.output;
  // A .msh that is a script in disguise.
  const auto msh = dir.write("fake.msh", "SystemCall \"true\";\n");
  run = run_cli("info " + msh.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "not a gmsh mesh file")) << run.output;
}

// Row 10: a script that never ends is stopped.
TEST(CliRobust, EndlessGeoIsStopped) {
  TempDir dir;
  const auto geo = dir.write("loop.geo", std::string(kCube) + "For i In {0:1e15}\n  x = i;\nEndFor\n");
  const CliRun run = run_cli("info " + geo.string() + " --geo-time-limit 1");
  EXPECT_EQ(run.code, 3) << run.output;
  EXPECT_TRUE(contains(run.output, "did not finish reading it in 1 s")) << run.output;
  EXPECT_LT(run.seconds, 20);
}

// Row 10: no FIFO, device or directory is read, and random bytes end in an error at once.
TEST(CliRobust, NonRegularAndRandomInputsAreRefusedQuickly) {
  TempDir dir;
  const fs::path fifo = dir.path() / "pipe.vtk";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  CliRun run = run_cli("info " + fifo.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "is not a regular file (a FIFO)")) << run.output;
  const fs::path zero = dir.path() / "zero.mesh";
  fs::create_symlink("/dev/zero", zero);
  run = run_cli("info " + zero.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "is not a regular file (a device)")) << run.output;
  fs::create_directory(dir.path() / "folder.vtk");
  EXPECT_EQ(run_cli("info " + (dir.path() / "folder.vtk").string()).code, 3);
  const fs::path fifo_journal = dir.path() / "j.jsonl";
  ASSERT_EQ(::mkfifo(fifo_journal.c_str(), 0600), 0);
  run = run_cli("run " + fifo_journal.string());
  EXPECT_EQ(run.code, 3);
  EXPECT_TRUE(contains(run.output, "is not a regular file")) << run.output;

  std::string bytes(200000, '\0');
  std::uint64_t x = 88172645463325252ULL;
  for (char& c : bytes) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    c = static_cast<char>(x);
  }
  for (const std::string name : {"r.mesh", "r.vtk", "r.msh", "r.jsonl"}) {
    const auto p = dir.write(name, bytes);
    run = run_cli((name == "r.jsonl" ? "run " : "info ") + p.string());
    EXPECT_EQ(run.code, 3) << name << ": " << run.output;
    EXPECT_LT(run.seconds, 5) << name;
  }
}

// Row 7: a journal whose last line was cut short replays every complete line and says so.
TEST(CliRobust, TornLastJournalLineIsReported) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  const auto journal = dir.write("j.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1000}\n{\"cmd\":\"frame\"}\n{\"cmd\":\"sh");
  CliRun run = run_cli("run " + journal.string() + " --json");
  EXPECT_EQ(run.code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "j.jsonl:3: the last line is incomplete")) << run.output;
  EXPECT_TRUE(contains(run.output, "\"singularity\"")) << run.output;  // the frame command ran
  // A bad line that ends with its newline is no torn line: an error as before.
  const auto bad = dir.write("b.jsonl", "{\"cmd\":\"load\",\"path\":\"cube.geo\",\"tets\":1000}\n{\"cmd\":\"sh\n");
  run = run_cli("run " + bad.string());
  EXPECT_EQ(run.code, 3) << run.output;
  // JSON nested past the limit is refused before parsing.
  const auto deep = dir.write("d.jsonl", std::string(100000, '[') + std::string(100000, ']') + "\n");
  run = run_cli("run " + deep.string());
  EXPECT_EQ(run.code, 3) << run.output;
  EXPECT_TRUE(contains(run.output, "nested deeper than 32 levels")) << run.output;
}

// Rows 6, 8: exports never write through a link, and a full disk is an error, not a signal.
TEST(CliRobust, ExportsAreExclusiveAndSurviveAFullDisk) {
  TempDir dir;
  dir.write("cube.geo", kCube);
  const auto outside = dir.write("outside.txt", "keep me");
  fs::create_directory(dir.path() / "work");
  fs::create_symlink(outside, dir.path() / "work" / "out.vtu.tmp");
  fs::create_symlink(outside, dir.path() / "work" / "linked.vtu");
  const std::string prefix_journal =
      "{\"cmd\":\"load\",\"path\":\"../cube.geo\",\"tets\":1000}\n{\"cmd\":\"frame\"}\n"
      "{\"cmd\":\"sheet\",\"at\":[0.47,0.52,0.49],\"dir\":[1,0,0]}\n{\"cmd\":\"sheet\",\"at\":[0.47,0.52,0.49],\"dir\":[0,1,0]}\n"
      "{\"cmd\":\"sheet\",\"at\":[0.47,0.52,0.49],\"dir\":[0,0,1]}\n{\"cmd\":\"hex\",\"cells\":16}\n";
  const auto journal = dir.write("work/j.jsonl", prefix_journal + "{\"cmd\":\"export\",\"path\":\"out.vtu\"}\n"
                                                                  "{\"cmd\":\"export\",\"path\":\"linked.vtu\"}\n");
  CliRun run = run_cli("run " + journal.string());
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_EQ(read_all(outside), "keep me");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir.path() / "work" / "out.vtu")));
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir.path() / "work" / "linked.vtu")));  // the link replaced

  // A full disk (a file size limit: writes fail with EFBIG): an error, exit 3, nothing left behind.
  for (const std::string name : {"full.cgns", "full.vtu", "full.msh", "full.exo"}) {
    const auto j = dir.write("work/full.jsonl", prefix_journal + "{\"cmd\":\"export\",\"path\":\"" + name + "\"}\n");
    run = run_cli("run " + j.string(), "trap \"\" XFSZ; ulimit -f 64;");
    EXPECT_EQ(run.code, 3) << name << ": " << run.output;
    EXPECT_TRUE(contains(run.output, name + ": cannot write")) << run.output;
    EXPECT_FALSE(fs::exists(dir.path() / "work" / name));
    EXPECT_EQ(leftovers(dir.path() / "work"), 1) << name;  // only the planted out.vtu.tmp link
  }
}

int taken_port(int& fd) {
  fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 1) != 0) return -1;
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  return ntohs(addr.sin_port);
}

// A stale temporary (".NAME.<12 hex>.tmp", older than the process) that a killed export left.
fs::path plant_stale_temporary(const fs::path& folder) {
  const fs::path p = folder / ".out.vtu.0123456789ab.tmp";
  std::ofstream(p) << "partial";
  const auto an_hour_ago = fs::file_time_type::clock::now() - std::chrono::hours(1);
  fs::last_write_time(p, an_hour_ago);
  return p;
}

// Row 14: a serve that fails to start leaves no journal behind. Whatever its end, serve and run
// remove at start what killed exports left in their folders.
TEST(CliRobust, FailedServeLeavesNoJournal) {
  TempDir dir;
  const fs::path runs = dir.path() / "run";
  fs::create_directories(runs / "out");
  const fs::path stale_run = plant_stale_temporary(runs);
  const fs::path stale_out = plant_stale_temporary(runs / "out");
  const auto journal = dir.write("run/j.jsonl", "");
  CliRun run = run_cli("run " + journal.string() + " --out " + (runs / "out").string());
  EXPECT_FALSE(fs::exists(stale_run)) << run.output;
  EXPECT_FALSE(fs::exists(stale_out)) << run.output;

  const fs::path stale = plant_stale_temporary(dir.path());
  dir.write("notes.txt", "keep");
  int fd = -1;
  const int port = taken_port(fd);
  ASSERT_GT(port, 0);
  run = run_cli("serve --port " + std::to_string(port) + " --dir " + dir.path().string());
  ::close(fd);
  EXPECT_EQ(run.code, 3) << run.output;
  EXPECT_FALSE(fs::exists(stale)) << run.output;
  EXPECT_EQ(read_all(dir.path() / "notes.txt"), "keep");
  run = run_cli("serve " + (dir.path() / "missing.vtk").string() + " --port 0 --dir " + dir.path().string());
  EXPECT_EQ(run.code, 3) << run.output;
  int journals = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) journals += e.path().extension() == ".jsonl";
  EXPECT_EQ(journals, 0);
}

}  // namespace
