// Files under a full disk, links and non-regular files; model scripts that try to run code.
#include <gtest/gtest.h>

#include <csignal>
#include <ctime>
#include <fcntl.h>
#include <fstream>
#include <sys/resource.h>
#include <sys/stat.h>

#include "dualblock/io/atomic_write.h"
#include "dualblock/io/geo_safety.h"
#include "dualblock/io/load_model.h"
#include "dualblock/io/text_scanner.h"
#include "support/temp_dir.h"

namespace dualblock {
namespace {

namespace fs = std::filesystem;
using dualblock::testing::TempDir;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

// Writes past `bytes` fail with EFBIG while it lives: a full disk without filling one.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &old_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limit = old_;
    limit.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

TEST(AtomicWrite, ReplacesALinkNeverWritesThroughIt) {
  TempDir dir;
  const auto outside = dir.write("outside.txt", "keep");
  fs::create_directory(dir.path() / "work");
  fs::create_symlink(outside, dir.path() / "work" / "out.txt");
  fs::create_symlink(outside, dir.path() / "work" / "out.txt.tmp");  // the old fixed temporary name
  ASSERT_TRUE(write_file_atomically(dir.path() / "work" / "out.txt", "new").ok());
  EXPECT_EQ(read_all(outside), "keep");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir.path() / "work" / "out.txt")));
  EXPECT_EQ(read_all(dir.path() / "work" / "out.txt"), "new");
  EXPECT_EQ(entries(dir.path() / "work"), 2u);  // out.txt and the planted link, no temporary file
}

TEST(AtomicWrite, AFullDiskLeavesNothing) {
  TempDir dir;
  const auto target = dir.write("out.txt", "old");
  {
    FileSizeLimit limit(1000);
    const Status ok = write_file_atomically(target, std::string(5000, 'x'));
    ASSERT_FALSE(ok.ok());
    EXPECT_TRUE(contains(ok.error().message, "out.txt: cannot write")) << ok.error().message;
  }
  EXPECT_EQ(read_all(target), "old");
  EXPECT_EQ(entries(dir.path()), 1u);
  const Status missing = write_file_atomically(dir.path() / "no" / "out.txt", "x");
  EXPECT_FALSE(missing.ok());
}

TEST(AtomicWrite, AFailedAppendTruncatesBack) {
  TempDir dir;
  const auto journal = dir.write("j.jsonl", "{\"cmd\":\"frame\"}\n");
  {
    FileSizeLimit limit(fs::file_size(journal) + 5);  // the next line gets 5 bytes in, then EFBIG
    const Status ok = append_line_synced(journal, "{\"cmd\":\"check\",\"relax_3_5\":true}");
    ASSERT_FALSE(ok.ok());
    EXPECT_TRUE(contains(ok.error().message, "the journal is unchanged")) << ok.error().message;
  }
  EXPECT_EQ(read_all(journal), "{\"cmd\":\"frame\"}\n");
  // The next append starts on a line of its own.
  ASSERT_TRUE(append_line_synced(journal, "{\"cmd\":\"undo\"}").ok());
  EXPECT_EQ(read_all(journal), "{\"cmd\":\"frame\"}\n{\"cmd\":\"undo\"}\n");
  // A journal that is no regular file is refused.
  fs::create_directory(dir.path() / "folder.jsonl");
  EXPECT_FALSE(append_line_synced(dir.path() / "folder.jsonl", "{}").ok());
}

// Sets the modification time of `p` itself (a link, not its target) to an hour ago.
void make_old(const fs::path& p) {
  timespec times[2];
  ::clock_gettime(CLOCK_REALTIME, &times[0]);
  times[0].tv_sec -= 3600;
  times[1] = times[0];
  ASSERT_EQ(::utimensat(AT_FDCWD, p.c_str(), times, AT_SYMLINK_NOFOLLOW), 0) << p;
}

// An export killed before its rename (kill -9) left its temporary: the next export into that folder
// removes it, and nothing else: not a fresh one (another writer's), not another name, type or a link.
TEST(AtomicWrite, StaleTemporariesOfKilledExportsAreRemoved) {
  TempDir dir;
  const auto outside = dir.write("outside.txt", "keep");
  const fs::path work = dir.path() / "work";
  fs::create_directory(work);
  const auto file_of = [&](const std::string& name) {
    std::ofstream(work / name) << "old";
    make_old(work / name);
  };
  file_of(".out.vtk.0123456789ab.tmp");    // stale: removed
  file_of(".out.vtk.tmp");                 // not our pattern: kept
  file_of(".out.vtk.0123456789AB.tmp");    // upper-case hex: kept
  file_of(".out.vtk.0123456789a.tmp");     // 11 digits: kept
  file_of("out.vtk.0123456789ab.tmp");     // not hidden: kept
  file_of("notes.txt");
  std::ofstream(work / ".fresh.vtk.00000000000f.tmp") << "being written";  // newer than this process: kept
  fs::create_symlink(outside, work / ".link.vtk.0123456789ab.tmp");
  make_old(work / ".link.vtk.0123456789ab.tmp");
  fs::create_directory(work / ".folder.vtk.0123456789ab.tmp");  // a folder of a file's name: kept
  make_old(work / ".folder.vtk.0123456789ab.tmp");
  // A CGNS/Exodus private folder holding its old file: removed; one holding a link: kept.
  const fs::path stale_dir = work / ".out.cgns.00112233aabb.tmpdir";
  const fs::path linked_dir = work / ".out.exo.00112233aabb.tmpdir";
  for (const fs::path& d : {stale_dir, linked_dir}) {
    ASSERT_EQ(::mkdir(d.c_str(), 0700), 0);
    std::ofstream(d / "mesh.cgns") << "old";
    make_old(d / "mesh.cgns");
  }
  fs::create_symlink(outside, linked_dir / "link");
  make_old(linked_dir / "link");
  make_old(stale_dir);
  make_old(linked_dir);

  ASSERT_TRUE(write_file_atomically(work / "out.vtk", "new").ok());
  EXPECT_EQ(read_all(work / "out.vtk"), "new");
  EXPECT_FALSE(fs::exists(fs::symlink_status(work / ".out.vtk.0123456789ab.tmp")));
  EXPECT_FALSE(fs::exists(fs::symlink_status(stale_dir)));
  for (const char* kept : {".out.vtk.tmp", ".out.vtk.0123456789AB.tmp", ".out.vtk.0123456789a.tmp",
                           "out.vtk.0123456789ab.tmp", "notes.txt", ".fresh.vtk.00000000000f.tmp"})
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(work / kept))) << kept;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(work / ".link.vtk.0123456789ab.tmp")));
  EXPECT_TRUE(fs::is_directory(fs::symlink_status(work / ".folder.vtk.0123456789ab.tmp")));
  EXPECT_TRUE(fs::is_regular_file(linked_dir / "mesh.cgns"));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(linked_dir / "link")));
  EXPECT_EQ(read_all(outside), "keep");
  EXPECT_EQ(entries(work), 10u);  // the 9 kept (the linked folder among them) and out.vtk
  // A second export finds nothing more to remove.
  EXPECT_EQ(remove_stale_temporaries(work), 0u);
  // The start of this process is known and in the past.
  const auto start = process_start_time();
  ASSERT_TRUE(start.has_value());
  EXPECT_LE(*start, std::chrono::system_clock::now());
}

TEST(InputFiles, NonRegularFilesAreRefusedWithoutReading) {
  TempDir dir;
  const fs::path fifo = dir.path() / "pipe.vtk";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto text = read_text_file(fifo);  // would block on open, then read for ever
  ASSERT_FALSE(text.ok());
  EXPECT_TRUE(contains(text.error().message, "a FIFO")) << text.error().message;
  text = read_text_file("/dev/zero");
  ASSERT_FALSE(text.ok());
  EXPECT_TRUE(contains(text.error().message, "a device")) << text.error().message;
  EXPECT_FALSE(read_text_file(dir.path()).ok());
  EXPECT_FALSE(check_input_file(fifo).ok());
  EXPECT_TRUE(check_input_file(dir.write("a.vtk", "x")).ok());
  const auto model = load_model(fifo);
  ASSERT_FALSE(model.ok());
  EXPECT_TRUE(contains(model.error().message, "a FIFO")) << model.error().message;
}

Status geo(const TempDir& dir, const std::string& text) { return check_geo_script(dir.write("m.geo", text)); }

TEST(GeoSafety, RefusesWhatRunsCodeOrReachesOut) {
  TempDir dir;
  EXPECT_TRUE(geo(dir, "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n").ok());
  // Words in comments and strings are no commands.
  EXPECT_TRUE(geo(dir, "// SystemCall \"x\";\n/* Exit; */\nPrintf(\"System Exit\");\n").ok());
  for (const std::string bad :
       {"System \"rm -rf x\";", "SystemCall \"x\";", "NonBlockingSystemCall \"x\";", "Exit;", "OnelabRun(\"a\", \"b\");",
        "Printf(\"x\") > \"out.txt\";", "Printf(\"x\") >> \"out\";", "Save \"out.msh\";", "Print \"x.png\";",
        "CreateDir \"d\";", "DeleteFile \"f\";", "x = GetEnv(\"HOME\");", "Solver.Executable0 = \"sh\";",
        "General.TextEditor = \"sh -c x\";", "Include StrCat(\"/etc\", \"/passwd\");", "Include \"/etc/passwd\";",
        "Merge \"../up.msh\";", "ShapeFromFile(\"/etc/hosts\");", "Plugin(Crack).Run;"}) {
    const Status ok = geo(dir, "Point(1) = {0,0,0};\n" + bad + "\n");
    ASSERT_FALSE(ok.ok()) << bad;
    EXPECT_TRUE(contains(ok.error().message, "m.geo:2:")) << ok.error().message;
    EXPECT_TRUE(contains(ok.error().message, "--trust-geo")) << ok.error().message;
    EXPECT_FALSE(contains(ok.error().message, "passwd")) << ok.error().message;  // the path is not echoed
  }
  // A file inside the folder may be included; a link from inside to outside may not.
  dir.write("inner.geo", "Point(2) = {1,0,0};\n");
  EXPECT_TRUE(geo(dir, "Include \"inner.geo\";\n").ok());
  fs::create_symlink("/etc/passwd", dir.path() / "link.geo");
  EXPECT_FALSE(geo(dir, "Include \"link.geo\";\n").ok());
  // Including itself is a loop gmsh would follow until it runs out of file handles: refused.
  EXPECT_FALSE(geo(dir, "Include \"m.geo\";\n").ok());
}

TEST(GeoSafety, MshMustBeAMesh) {
  TempDir dir;
  EXPECT_TRUE(check_msh_header(dir.write("a.msh", "\n$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")).ok());
  EXPECT_FALSE(check_msh_header(dir.write("b.msh", "SystemCall \"x\";\n")).ok());
  EXPECT_FALSE(check_msh_header(dir.write("c.msh", "")).ok());
}

// A .geo that includes itself, or two that include each other: gmsh would follow the loop until it
// runs out of file handles (14 s, then a misleading error).
TEST(GeoSafety, IncludeLoopsAreRefused) {
  TempDir dir;
  const auto self = dir.write("self.geo", "Include \"self.geo\";\n");
  auto ok = check_geo_script(self);
  ASSERT_FALSE(ok.ok());
  EXPECT_EQ(ok.error().message, self.string() + ":1: 'Include' of self.geo, which is already being read (an include loop); refused");
  dir.write("b.geo", "// b\nInclude \"a.geo\";\n");
  const auto a = dir.write("a.geo", "Include \"b.geo\";\n");
  ok = check_geo_script(a);
  ASSERT_FALSE(ok.ok());
  EXPECT_EQ(ok.error().message,
            (dir.path() / "b.geo").string() + ":2: 'Include' of a.geo, which is already being read (an include loop); refused");
  // The same file twice, not in a loop, is fine.
  dir.write("part.geo", "x = 1;\n");
  EXPECT_TRUE(check_geo_script(dir.write("twice.geo", "Include \"part.geo\";\nInclude \"part.geo\";\n")).ok());
}

TEST(GeoSafety, LoadLimits) {
  TempDir dir;
  const auto cube = dir.write("cube.geo", "SetFactory(\"OpenCASCADE\");\nBox(1) = {0,0,0,1,1,1};\n");
  LoadOptions options;
  options.target_tets = kMaxTets + 1;
  auto model = load_model(cube, options);
  ASSERT_FALSE(model.ok());
  EXPECT_TRUE(contains(model.error().message, "over the limit of 5000000 tets")) << model.error().message;
  options.target_tets.reset();
  options.size = 1e-4;
  model = load_model(cube, options);
  ASSERT_FALSE(model.ok());
  EXPECT_TRUE(contains(model.error().message, "gives about 4.7e+12 tets")) << model.error().message;
  // An endless script is stopped at the time limit.
  const auto loop = dir.write("loop.geo", "SetFactory(\"OpenCASCADE\");\nFor i In {0:1e15}\n  x = i;\nEndFor\n");
  LoadOptions timed;
  timed.geo_time_limit_s = 0.5;
  model = load_model(loop, timed);
  ASSERT_FALSE(model.ok());
  EXPECT_TRUE(contains(model.error().message, "did not finish reading it in 0.5 s")) << model.error().message;
}

}  // namespace
}  // namespace dualblock
