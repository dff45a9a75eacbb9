// .msh files that declare more than they hold are refused before gmsh allocates by their counts;
// what gmsh itself writes, in every version and encoding, passes and loads.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "dualblock/io/load_model.h"
#include "dualblock/io/msh_precheck.h"
#include "support/temp_dir.h"

namespace dualblock {
namespace {

namespace fs = std::filesystem;
using dualblock::testing::TempDir;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string refusal(std::string_view text) {
  const Status s = check_msh_counts(text, "t.msh");
  return s.ok() ? std::string() : s.error().message;
}

constexpr const char* kBoxGeo = R"(SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 2, 3};
Physical Volume("solid") = {1};
Physical Surface("skin") = {1:6};
Mesh.MeshSizeMax = 0.8;
)";

// gmsh's own writer: 2.2, 4.0 and 4.1, ASCII and binary, with physical groups.
TEST(MshPrecheck, WhatGmshWritesIsAcceptedAndLoads) {
  TempDir dir;
  const fs::path geo = dir.write("box.geo", kBoxGeo);
  for (const char* format : {"msh22", "msh40", "msh41"})
    for (const char* binary : {"", " -bin"}) {
      if (std::string(format) == "msh40" && *binary) continue;  // gmsh writes no binary 4.0
      const fs::path out = dir.path() / (std::string(format) + (*binary ? "_bin" : "") + ".msh");
      const std::string cmd = "gmsh -3 -v 0 -format " + std::string(format) + binary + " '" + geo.string() + "' -o '" +
                              out.string() + "' >/dev/null 2>&1";
      ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
      const std::string bytes = read_all(out);
      SCOPED_TRACE(out.filename().string());
      EXPECT_EQ(refusal(bytes), "");
      const auto model = load_model(out);
      ASSERT_TRUE(model.ok()) << model.error().message;
      EXPECT_GT(model->mesh.num_tets(), 20u);
      // Cut in half: refused here or by gmsh, never a crash.
      const fs::path cut = dir.write("cut_" + out.filename().string(), bytes.substr(0, bytes.size() / 2));
      EXPECT_FALSE(load_model(cut).ok());
    }
}

TEST(MshPrecheck, EachSectionsCountIsBoundedByTheBytesAfterIt) {
  const std::string head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  EXPECT_NE(refusal(head + "$Nodes\n1 300000000 1 300000000\n2 1 0 3\n").find("$Nodes: 300000000 declared"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$Nodes\n1 3 1 3\n3 1 0 900000000\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n")
                .find("$Nodes block 1 (entity 1 of dimension 3): 900000000 declared"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$Elements\n1 400000000 1 400000000\n3 1 4 1\n1 1 2 3 4\n$EndElements\n")
                .find("$Elements: 400000000 declared"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$Elements\n1 1 1 1\n3 1 4 70000000\n1 1 2 3 4\n$EndElements\n")
                .find("$Elements block 1 (entity 1, type 4): 70000000 declared"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$Entities\n0 1 0 0\n7 0 0 0 1 1 1 5000000000 1 2 1 2\n$EndEntities\n")
                .find("$Entities curves 7 (physical tags): 5000000000 declared"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$PhysicalNames\n99999999\n3 1 \"a\"\n$EndPhysicalNames\n").find("$PhysicalNames"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$NodeData\n1\n\"v\"\n1\n0.0\n3\n0\n1\n800000000\n1 2.0\n$EndNodeData\n")
                .find("data section (entries): 800000000 declared"),
            std::string::npos);
  // The line of the refused count is named.
  EXPECT_EQ(refusal(head + "$Nodes\n1 300000000 1 300000000\n").rfind("t.msh:5: ", 0), 0u);
  // Version 2: element tag counts, binary node records.
  const std::string v2 = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  EXPECT_NE(refusal(v2 + "$Nodes\n90000000\n1 0 0 0\n$EndNodes\n").find("$Nodes (nodes): 90000000 declared"),
            std::string::npos);
  EXPECT_NE(refusal(v2 + "$Elements\n1\n1 4 800000000 1 2 3 4\n$EndElements\n").find("element 1 (its tag count)"),
            std::string::npos);
  // Well-formed small sections pass.
  EXPECT_EQ(refusal(head + "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n"), "");
}

TEST(MshPrecheck, BinaryCountsAreBoundedToo) {
  std::string bytes = "$MeshFormat\n4.1 1 8\n";
  const auto put = [&bytes](const auto v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(std::int32_t{1});
  bytes += "\n$EndMeshFormat\n$Nodes\n";
  put(std::uint64_t{1}), put(std::uint64_t{0}), put(std::uint64_t{1}), put(std::uint64_t{3});
  put(std::int32_t{3}), put(std::int32_t{1}), put(std::int32_t{0}), put(std::uint64_t{1} << 40);
  bytes += "\n$EndNodes\n";
  EXPECT_NE(refusal(bytes).find("$Nodes block 1 (entity 1 of dimension 3): 1099511627776 declared"), std::string::npos);
  // Version 2: an element header (type, elements following, tags) larger than the records after it.
  std::string v2 = "$MeshFormat\n2.2 1 8\n";
  bytes.swap(v2);
  put(std::int32_t{1});
  bytes += "\n$EndMeshFormat\n$Elements\n1\n";
  put(std::int32_t{4}), put(std::int32_t{1}), put(std::int32_t{1600000000});
  bytes += "\n$EndElements\n";
  EXPECT_NE(refusal(bytes).find("$Elements header (type 4, 1600000000 tags): 1 declared"), std::string::npos);
}

TEST(MshPrecheck, LoadRefusesAHundredByteFileDeclaringMillionsOfNodes) {
  TempDir dir;
  const fs::path file = dir.write("huge.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 300000000 1 300000000\n"
                                              "2 1 0 300000000\n");
  const auto model = load_model(file);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find(file.string() + ":5: $Nodes: 300000000 declared"), std::string::npos)
      << model.error().message;
}

// A version 2 file labelled 4.1 (found by the msh_loader fuzz target; gmsh 4.8 aborts on it): its
// layout does not match its counts, and the precheck says where.
TEST(MshPrecheck, ALayoutThatDoesNotMatchItsVersionIsRefused) {
  const fs::path file = fs::path(DUALBLOCK_TEST_DATA_DIR) / "corrupt" / "v2_layout_as_41.msh";
  const auto model = load_model(file);
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.error().message, file.string() + ":13: $Nodes block 2: node tag 1 is outside [0, 0]");
}

// A section named "$Elemen" before the real $Elements (found by the msh_loader fuzz target; gmsh 4.8
// crashes in MElementFactory on it): its end marker is not "$EndElements", so the file is refused.
TEST(MshPrecheck, ASectionEndsOnlyAtItsOwnWholeMarker) {
  const fs::path file = fs::path(DUALBLOCK_TEST_DATA_DIR) / "corrupt" / "v2_section_name_prefix_of_elements.msh";
  const auto model = load_model(file);
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.error().message, file.string() + ":27: $Elemen has no $EndElemen");
}

// The same labelled 4.0: gmsh 4.8 crashes on it, or reads it and corrupts its heap (a crash later).
TEST(MshPrecheck, TheSameLabelled40IsRefusedToo) {
  const fs::path file = fs::path(DUALBLOCK_TEST_DATA_DIR) / "corrupt" / "v2_layout_as_40.msh";
  const auto model = load_model(file);
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.error().message, file.string() + ":12: $Nodes block 1: its 2 nodes exceed the 1 $Nodes declares");
  TempDir dir;
  const fs::path geo = dir.write("box.geo", kBoxGeo);
  EXPECT_TRUE(load_model(geo).ok());
}

TEST(MshPrecheck, StructureAgainstCountsAndTags) {
  const std::string head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  const std::string nodes = "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n";
  EXPECT_NE(refusal("$MeshFormat\n4.2 0 8\n$EndMeshFormat\n").find("version '4.2' is not one gmsh writes"),
            std::string::npos);
  EXPECT_NE(refusal("$MeshFormat\n4 1 8\n").find("binary version 4.0 is not read"), std::string::npos);
  // Found by the msh_loader fuzz target: a physical name of dimension 6 crashed gmsh 4.8.
  EXPECT_NE(refusal(head + "$PhysicalNames\n1\n6 1 \"solid\"\n$EndPhysicalNames\n").find("dimension 6 is not 0-3"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$PhysicalNames\n1\n3 1 \"solid\"\n$EndPhysicalNaems\n").find("'$EndPhysicalNaems' follows"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$Comments\nx\n").find("$Comments has no $EndComments"), std::string::npos);
  EXPECT_NE(refusal("$MeshFormat\n4.1 1 8\n$EndMeshFormat\n$Nodes\n").find("the marker after the version line"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$Nodes\n1 3 1 3\n2 1 0 2\n1\n2\n0 0 0\n1 0 0\n$EndNodes\n")
                .find("its blocks hold 2 nodes, not the 3 it declares"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n7\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n")
                .find("node tag 7 is outside [1, 3]"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 x\n1 0 0\n0 1 0\n$EndNodes\n")
                .find("expected a number, found 'x'"),
            std::string::npos);
  EXPECT_NE(refusal(head + nodes + "$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 9\n$EndElements\n")
                .find("node 9 is outside the node tags [1, 3]"),
            std::string::npos);
  EXPECT_NE(refusal(head + nodes + "$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 3 4\n$EndElements\n")
                .find("'4' follows, not $EndElements"),
            std::string::npos);
  EXPECT_NE(refusal(head + nodes + "$Elements\n1 1 1 1\n2 1 77 1\n1 1 2 3\n$EndElements\n")
                .find("element type 77 is not one dualblock reads"),
            std::string::npos);
  EXPECT_NE(refusal(head + "$Entities\n1 1 0 0\n1 0 0 0 0\n1 0 0 0 1 0 0 0 2 1 -5\n$EndEntities\n")
                .find("bounding entity -5 of dimension 0 is not in $Entities"),
            std::string::npos);
  EXPECT_EQ(refusal(head + "$Entities\n2 1 0 0\n1 0 0 0 0\n2 1 0 0 0\n1 0 0 0 1 0 0 0 2 1 -2\n$EndEntities\n" + nodes +
                    "$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 3\n$EndElements\n"),
            "");
}

}  // namespace
}  // namespace dualblock
