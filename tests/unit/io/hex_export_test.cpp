#include "dualblock/io/export_hex_mesh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cgnslib.h>
#include <exodusII.h>

#include "dualblock/io/cgns_writer.h"
#include "dualblock/io/medit_hex_writer.h"
#include "dualblock/io/msh_writer.h"
#include "dualblock/io/vtu_writer.h"
#include "support/external_tools.h"
#include "support/temp_dir.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

namespace dualblock {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using dualblock::testing::TempDir;

// ---------------------------------------------------------------------------------------------
// Hand-built block-structured meshes: blocks are boxes of one global lattice of L cells, each
// with its own local axes (a signed permutation of x, y, z with determinant +1), so that blocks
// share the lattice's nodes and a rotated block has its i, j, k along other global axes.

using Int3 = std::array<int, 3>;

struct LatticeBlock {
  Int3 origin;               // lattice point of local (0, 0, 0)
  Int3 cells;                // along local i, j, k
  std::array<Int3, 3> axes;  // lattice direction of local i, j, k
};

constexpr std::array<Int3, 3> kIdentity = {Int3{1, 0, 0}, Int3{0, 1, 0}, Int3{0, 0, 1}};

// Smoothly distorted so that the scaled Jacobian is not 1 and differs between corners.
Vec3 lattice_position(int i, int j, int k) {
  return {i + 0.12 * std::sin(1.3 * j + 0.7 * k), j + 0.09 * std::cos(0.9 * i + 1.1 * k) + 0.05 * i * k,
          k + 0.07 * std::sin(0.8 * i + 0.6 * j)};
}

// Surfaces: 2 * axis + side (x min, x max, y min, ...), the part being the lattice's box.
HexMesh lattice_mesh(const Int3& lattice, const std::vector<LatticeBlock>& blocks) {
  HexMesh mesh;
  const auto lattice_id = [&](const Int3& p) {
    return static_cast<std::uint32_t>(p[0] + (lattice[0] + 1) * (p[1] + (lattice[1] + 1) * p[2]));
  };
  std::vector<Int3> where;
  for (int k = 0; k <= lattice[2]; ++k)
    for (int j = 0; j <= lattice[1]; ++j)
      for (int i = 0; i <= lattice[0]; ++i) {
        mesh.points.push_back(lattice_position(i, j, k));
        where.push_back({i, j, k});
        int bounds = 0;
        for (int d = 0; d < 3; ++d) bounds += where.back()[d] == 0 || where.back()[d] == lattice[d];
        mesh.point_on.push_back({static_cast<std::uint8_t>(3 - bounds), 0});
      }
  for (std::uint32_t b = 0; b < blocks.size(); ++b) {
    const LatticeBlock& lb = blocks[b];
    const auto local = [&](int a, int bb, int c) {
      Int3 p = lb.origin;
      for (int d = 0; d < 3; ++d) p[d] += a * lb.axes[0][d] + bb * lb.axes[1][d] + c * lb.axes[2][d];
      return lattice_id(p);
    };
    HexBlockGrid grid;
    grid.cells = {std::uint32_t(lb.cells[0]), std::uint32_t(lb.cells[1]), std::uint32_t(lb.cells[2])};
    grid.first_hex = static_cast<std::uint32_t>(mesh.hexes.size());
    for (int c = 0; c <= lb.cells[2]; ++c)
      for (int bb = 0; bb <= lb.cells[1]; ++bb)
        for (int a = 0; a <= lb.cells[0]; ++a) grid.nodes.push_back(local(a, bb, c));
    for (int c = 0; c < lb.cells[2]; ++c)
      for (int bb = 0; bb < lb.cells[1]; ++bb)
        for (int a = 0; a < lb.cells[0]; ++a) {
          mesh.hexes.push_back({local(a, bb, c), local(a + 1, bb, c), local(a + 1, bb + 1, c), local(a, bb + 1, c),
                                local(a, bb, c + 1), local(a + 1, bb, c + 1), local(a + 1, bb + 1, c + 1),
                                local(a, bb + 1, c + 1)});
          mesh.hex_block.push_back(b);
        }
    mesh.blocks.push_back(std::move(grid));
  }
  // Outward faces of a VTK hexahedron; a face met once is on the boundary.
  constexpr int kFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  std::map<std::array<std::uint32_t, 4>, int> count;
  for (const auto& h : mesh.hexes)
    for (const auto& f : kFaces) {
      std::array<std::uint32_t, 4> key = {h[f[0]], h[f[1]], h[f[2]], h[f[3]]};
      std::sort(key.begin(), key.end());
      ++count[key];
    }
  for (std::uint32_t h = 0; h < mesh.hexes.size(); ++h)
    for (const auto& f : kFaces) {
      BoundaryQuad q;
      q.nodes = {mesh.hexes[h][f[0]], mesh.hexes[h][f[1]], mesh.hexes[h][f[2]], mesh.hexes[h][f[3]]};
      auto key = q.nodes;
      std::sort(key.begin(), key.end());
      if (count[key] != 1) continue;
      q.hex = h;
      for (int d = 0; d < 3; ++d)
        for (int side = 0; side < 2; ++side) {
          bool all = true;
          for (std::uint32_t v : q.nodes) all = all && where[v][d] == (side ? lattice[d] : 0);
          if (all) q.surface = SurfaceId(2 * d + side);
        }
      mesh.boundary.push_back(q);
    }
  std::stable_sort(mesh.boundary.begin(), mesh.boundary.end(), [](const BoundaryQuad& a, const BoundaryQuad& b) {
    return a.surface.value != b.surface.value ? a.surface.value < b.surface.value : a.hex < b.hex;
  });
  return mesh;
}

// Two 2x3x2 blocks side by side along x, both with the global axes.
HexMesh two_blocks() {
  return lattice_mesh({4, 3, 2}, {{{0, 0, 0}, {2, 3, 2}, kIdentity}, {{2, 0, 0}, {2, 3, 2}, kIdentity}});
}

// The same part, block 1 turned a quarter about z: its i along +y, j along -x, k along +z.
HexMesh rotated_blocks() {
  return lattice_mesh({4, 3, 2}, {{{0, 0, 0}, {2, 3, 2}, kIdentity},
                                  {{4, 0, 0}, {3, 2, 2}, {Int3{0, 1, 0}, Int3{-1, 0, 0}, Int3{0, 0, 1}}}});
}

// Block 1 with i along +z, j along +y, k along -x (a quarter turn about y).
HexMesh tilted_blocks() {
  return lattice_mesh({4, 3, 2}, {{{0, 0, 0}, {2, 3, 2}, kIdentity},
                                  {{4, 0, 0}, {2, 3, 2}, {Int3{0, 0, 1}, Int3{0, 1, 0}, Int3{-1, 0, 0}}}});
}

GeometryModel six_surfaces() {
  GeometryModel g;
  g.surfaces.resize(6);
  for (int s = 0; s < 6; ++s) g.surfaces[s].source_tag = 10 + s;
  return g;
}

// Verdict's hex scaled Jacobian (vtkMeshQuality's): the smallest determinant of the three
// normalised edge vectors at the 8 corners, and of the normalised principal axes at the centre.
double verdict_scaled_jacobian(const HexMesh& mesh, std::uint32_t h) {
  std::array<Vec3, 8> p;
  for (int i = 0; i < 8; ++i) p[i] = mesh.points[mesh.hexes[h][i]];
  const auto det = [](Vec3 a, Vec3 b, Vec3 c) { return dot(normalized(a), cross(normalized(b), normalized(c))); };
  double result = det((p[1] - p[0]) + (p[2] - p[3]) + (p[5] - p[4]) + (p[6] - p[7]),
                      (p[3] - p[0]) + (p[2] - p[1]) + (p[7] - p[4]) + (p[6] - p[5]),
                      (p[4] - p[0]) + (p[5] - p[1]) + (p[6] - p[2]) + (p[7] - p[3]));
  // Per corner: the neighbours along +i, +j, +k in the corner's own right-handed order.
  constexpr int kCorner[8][4] = {{0, 1, 3, 4}, {1, 2, 0, 5}, {2, 3, 1, 6}, {3, 0, 2, 7},
                                 {4, 7, 5, 0}, {5, 4, 6, 1}, {6, 5, 7, 2}, {7, 6, 4, 3}};
  for (const auto& c : kCorner) result = std::min(result, det(p[c[1]] - p[c[0]], p[c[2]] - p[c[0]], p[c[3]] - p[c[0]]));
  return result;
}

std::vector<double> scaled_jacobians(const HexMesh& mesh) {
  std::vector<double> sj;
  for (std::uint32_t h = 0; h < mesh.hexes.size(); ++h) sj.push_back(verdict_scaled_jacobian(mesh, h));
  return sj;
}

using dualblock::testing::Command;
using dualblock::testing::parse_keys;
Command run(const std::string& command) { return dualblock::testing::run_command(command); }

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(HexExportFixtures, AreValidBlockStructuredMeshes) {
  for (const HexMesh& mesh : {two_blocks(), rotated_blocks(), tilted_blocks()}) {
    EXPECT_EQ(mesh.points.size(), 5u * 4 * 3);
    EXPECT_EQ(mesh.hexes.size(), 24u);
    EXPECT_EQ(mesh.boundary.size(), 2u * (12 + 8 + 6));
    for (std::uint32_t h = 0; h < mesh.hexes.size(); ++h) EXPECT_GT(verdict_scaled_jacobian(mesh, h), 0.5) << h;
    EXPECT_TRUE(check_hex_mesh("fixture", mesh).ok());
  }
  // The distortion makes the quality vary: the VTK comparison below is not against a constant.
  const auto sj = scaled_jacobians(rotated_blocks());
  EXPECT_LT(*std::min_element(sj.begin(), sj.end()), 0.99);
}

// ---------------------------------------------------------------------------------------------
// VTU, checked by VTK itself (Debian python3-vtk9, run with the system interpreter).



std::map<std::string, std::string> vtk_check(const TempDir& dir, const fs::path& vtu) {
  const fs::path script = dir.write("vtk_check.py", dualblock::testing::kVtkQualityCheck);
  const Command r = run("/usr/bin/python3 " + script.string() + " " + vtu.string());
  EXPECT_EQ(r.status, 0) << "python3-vtk9 is needed (scripts/setup installs it): " << r.output;
  return parse_keys(r.output);
}

TEST(HexExportVtu, VtkReadsItAndItsScaledJacobianIsVerdicts) {
  TempDir dir;
  const HexMesh mesh = rotated_blocks();
  const std::vector<double> sj = scaled_jacobians(mesh);
  const fs::path path = dir.path() / "part.vtu";
  ASSERT_TRUE(export_hex_mesh(path, {&mesh, &sj, nullptr}).ok());
  const std::string bytes = read_all(path);
  EXPECT_THAT(bytes, HasSubstr("header_type=\"UInt64\""));
  EXPECT_THAT(bytes, HasSubstr("<AppendedData encoding=\"raw\">"));

  const auto keys = vtk_check(dir, path);
  EXPECT_EQ(keys.at("points"), "60");
  EXPECT_EQ(keys.at("cells"), "24");
  EXPECT_EQ(keys.at("hexahedra"), "24");
  const double min_sj = *std::min_element(sj.begin(), sj.end());
  EXPECT_NEAR(std::stod(keys.at("min_quality")), min_sj, 1e-6);
  EXPECT_NEAR(std::stod(keys.at("min_sj")), min_sj, 1e-12);
  EXPECT_LT(std::stod(keys.at("max_diff")), 1e-6);
  std::string blocks, dims;
  for (std::uint32_t b : mesh.hex_block) blocks += (blocks.empty() ? "" : ",") + std::to_string(b);
  for (const auto& c : mesh.point_on) dims += (dims.empty() ? "" : ",") + std::to_string(int(c.dim));
  EXPECT_EQ(keys.at("blocks"), blocks);
  EXPECT_EQ(keys.at("dims"), dims);
}

TEST(HexExportVtu, WithoutQualityOrClassificationTheArraysAreAbsent) {
  TempDir dir;
  HexMesh mesh = two_blocks();
  mesh.point_on.clear();
  const fs::path path = dir.path() / "bare.vtu";
  ASSERT_TRUE(write_hex_vtu(path, mesh, nullptr).ok());
  const std::string bytes = read_all(path);
  EXPECT_THAT(bytes, ::testing::Not(HasSubstr("scaled_jacobian")));
  EXPECT_THAT(bytes, ::testing::Not(HasSubstr("Name=\"dim\"")));
  const auto keys = vtk_check(dir, path);
  EXPECT_EQ(keys.at("cells"), "24");
  EXPECT_EQ(keys.count("min_sj"), 0u);
  EXPECT_EQ(keys.count("dims"), 0u);
}

TEST(HexExportVtu, RejectsAScaledJacobianOfTheWrongSize) {
  TempDir dir;
  const HexMesh mesh = two_blocks();
  const std::vector<double> sj(3, 1.0);
  const fs::path path = dir.path() / "part.vtu";
  const Status s = write_hex_vtu(path, mesh, &sj);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message, HasSubstr(path.string()));
  EXPECT_TRUE(files_in(dir.path()).empty());
}

// ---------------------------------------------------------------------------------------------
// gmsh .msh 4.1, read back by the gmsh binary.

// Counts of a .msh 4.1 file's elements by type, and its physical names.
struct MshSummary {
  std::map<int, std::size_t> elements_of_type;
  std::size_t nodes = 0;
  std::set<std::string> physical_names;
};
MshSummary summarise_msh(const std::string& text) {
  MshSummary s;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line == "$PhysicalNames") {
      std::size_t n = 0;
      in >> n;
      std::getline(in, line);
      for (std::size_t i = 0; i < n; ++i) {
        std::getline(in, line);
        s.physical_names.insert(line);
      }
    } else if (line == "$Nodes") {
      std::size_t blocks = 0, min_tag = 0, max_tag = 0;
      in >> blocks >> s.nodes >> min_tag >> max_tag;
    } else if (line == "$Elements") {
      std::size_t blocks = 0, total = 0, min_tag = 0, max_tag = 0;
      in >> blocks >> total >> min_tag >> max_tag;
      for (std::size_t b = 0; b < blocks; ++b) {
        int dim = 0, entity = 0, type = 0;
        std::size_t count = 0;
        in >> dim >> entity >> type >> count;
        std::getline(in, line);
        for (std::size_t e = 0; e < count; ++e) std::getline(in, line);
        s.elements_of_type[type] += count;
      }
    }
  }
  return s;
}

TEST(HexExportMsh, GmshReadsBackTheSameElements) {
  TempDir dir;
  const HexMesh mesh = rotated_blocks();
  const GeometryModel geometry = six_surfaces();
  const fs::path path = dir.path() / "part.msh";
  ASSERT_TRUE(export_hex_mesh(path, {&mesh, nullptr, &geometry}).ok());

  const MshSummary written = summarise_msh(read_all(path));
  EXPECT_EQ(written.nodes, 60u);
  EXPECT_EQ(written.elements_of_type.at(5), 24u);
  EXPECT_EQ(written.elements_of_type.at(3), 52u);
  EXPECT_EQ(written.physical_names,
            (std::set<std::string>{"3 1 \"block_0\"", "3 2 \"block_1\"", "2 1 \"surface_10\"", "2 2 \"surface_11\"",
                                   "2 3 \"surface_12\"", "2 4 \"surface_13\"", "2 5 \"surface_14\"",
                                   "2 6 \"surface_15\""}));

  // gmsh re-saves what it read; its file must hold the same elements and groups.
  const fs::path resaved = dir.path() / "resaved.msh";
  const Command r = run("gmsh -v 2 " + path.string() + " -save -format msh41 -o " + resaved.string());
  ASSERT_EQ(r.status, 0) << "the gmsh binary is needed (scripts/setup installs it): " << r.output;
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("Error")));
  const MshSummary read = summarise_msh(read_all(resaved));
  EXPECT_EQ(read.nodes, 60u);
  EXPECT_EQ(read.elements_of_type, written.elements_of_type);
  EXPECT_EQ(read.physical_names, written.physical_names);
}

TEST(HexExportMsh, SurfacesAreNamedByIndexWithoutGeometry) {
  TempDir dir;
  HexMesh mesh = two_blocks();
  mesh.boundary[0].surface = SurfaceId::invalid();
  const fs::path path = dir.path() / "part.msh";
  ASSERT_TRUE(write_hex_msh(path, mesh, nullptr).ok());
  const MshSummary written = summarise_msh(read_all(path));
  EXPECT_TRUE(written.physical_names.count("2 1 \"surface_0\""));
  EXPECT_TRUE(written.physical_names.count("2 6 \"surface_5\""));
  EXPECT_TRUE(written.physical_names.count("2 7 \"surface_unassigned\""));
  EXPECT_EQ(written.elements_of_type.at(3), 52u);
}

// ---------------------------------------------------------------------------------------------
// MEDIT .mesh, parsed here (the project's MEDIT reader reads tets only).

TEST(HexExportMedit, CountsReferencesAndPositiveVolumes) {
  TempDir dir;
  const HexMesh mesh = tilted_blocks();
  const fs::path path = dir.path() / "part.mesh";
  ASSERT_TRUE(export_hex_mesh(path, {&mesh, nullptr, nullptr}).ok());

  std::istringstream in(read_all(path));
  std::string word;
  int version = 0, dimension = 0;
  std::vector<Vec3> points;
  std::vector<int> point_ref;
  std::vector<std::array<int, 9>> hexes;
  std::vector<std::array<int, 5>> quads;
  bool ended = false;
  while (in >> word) {
    if (word == "MeshVersionFormatted") in >> version;
    else if (word == "Dimension") in >> dimension;
    else if (word == "Vertices") {
      std::size_t n = 0;
      in >> n;
      points.resize(n), point_ref.resize(n);
      for (std::size_t i = 0; i < n; ++i) in >> points[i][0] >> points[i][1] >> points[i][2] >> point_ref[i];
    } else if (word == "Hexahedra") {
      std::size_t n = 0;
      in >> n;
      hexes.resize(n);
      for (auto& h : hexes)
        for (int& v : h) in >> v;
    } else if (word == "Quadrilaterals") {
      std::size_t n = 0;
      in >> n;
      quads.resize(n);
      for (auto& q : quads)
        for (int& v : q) in >> v;
    } else if (word == "End") {
      ended = true;
    } else {
      FAIL() << "unexpected keyword " << word;
    }
  }
  EXPECT_TRUE(ended);
  EXPECT_EQ(version, 2);
  EXPECT_EQ(dimension, 3);
  ASSERT_EQ(points.size(), mesh.points.size());
  ASSERT_EQ(hexes.size(), mesh.hexes.size());
  ASSERT_EQ(quads.size(), mesh.boundary.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(points[i], mesh.points[i]);  // shortest round-trip text: exact
    EXPECT_EQ(point_ref[i], mesh.point_on[i].dim);
  }
  for (std::size_t h = 0; h < hexes.size(); ++h) {
    EXPECT_EQ(hexes[h][8], int(mesh.hex_block[h]) + 1);
    // MEDIT's hex: (01, 03, 04) is a direct trihedron at every corner, as for VTK.
    std::array<Vec3, 8> p;
    for (int i = 0; i < 8; ++i) {
      ASSERT_GE(hexes[h][i], 1);
      ASSERT_LE(hexes[h][i], int(points.size()));
      p[i] = points[hexes[h][i] - 1];
    }
    EXPECT_GT(dot(cross(p[1] - p[0], p[3] - p[0]), p[4] - p[0]), 0) << h;
    EXPECT_GT(dot(cross(p[5] - p[6], p[7] - p[6]), p[2] - p[6]), 0) << h;
  }
  std::map<int, int> quads_of_ref;
  for (const auto& q : quads) ++quads_of_ref[q[4]];
  EXPECT_EQ(quads_of_ref, (std::map<int, int>{{1, 6}, {2, 6}, {3, 8}, {4, 8}, {5, 12}, {6, 12}}));
}

// ---------------------------------------------------------------------------------------------
// CGNS, checked by cgnscheck and read back with libcgns.

struct CgnsZone {
  std::string name;
  std::array<cgsize_t, 9> size{};
  struct OneToOne {
    std::string name, donor;
    std::array<cgsize_t, 6> range{}, donor_range{};
    std::array<int, 3> transform{};
  };
  std::vector<OneToOne> connections;
  std::vector<std::string> bcs;
  std::size_t nodes = 0;
  std::vector<double> x;
};

std::vector<CgnsZone> read_cgns(const fs::path& path) {
  std::vector<CgnsZone> zones;
  int fn = 0;
  if (cg_open(path.c_str(), CG_MODE_READ, &fn) != CG_OK) {
    ADD_FAILURE() << cg_get_error();
    return zones;
  }
  int bases = 0, cell_dim = 0, phys_dim = 0, nzones = 0;
  char name[64];
  EXPECT_EQ(cg_nbases(fn, &bases), CG_OK);
  EXPECT_EQ(bases, 1);
  EXPECT_EQ(cg_base_read(fn, 1, name, &cell_dim, &phys_dim), CG_OK);
  EXPECT_EQ(cell_dim, 3);
  EXPECT_EQ(phys_dim, 3);
  cg_nzones(fn, 1, &nzones);
  for (int z = 1; z <= nzones; ++z) {
    CgnsZone zone;
    cg_zone_read(fn, 1, z, name, zone.size.data());
    zone.name = name;
    CGNS_ENUMT(ZoneType_t) type;
    cg_zone_type(fn, 1, z, &type);
    EXPECT_EQ(type, CGNS_ENUMV(Structured));
    int n1to1 = 0, nbocos = 0;
    cg_n1to1(fn, 1, z, &n1to1);
    for (int c = 1; c <= n1to1; ++c) {
      CgnsZone::OneToOne one;
      char donor[64];
      cg_1to1_read(fn, 1, z, c, name, donor, one.range.data(), one.donor_range.data(), one.transform.data());
      one.name = name;
      one.donor = donor;
      zone.connections.push_back(one);
    }
    cg_nbocos(fn, 1, z, &nbocos);
    for (int b = 1; b <= nbocos; ++b) {
      CGNS_ENUMT(BCType_t) bctype;
      CGNS_ENUMT(PointSetType_t) ptset;
      cgsize_t npnts = 0, normal_size = 0;
      int normal_index[3], ndataset = 0;
      CGNS_ENUMT(DataType_t) normal_type;
      cg_boco_info(fn, 1, z, b, name, &bctype, &ptset, &npnts, normal_index, &normal_size, &normal_type, &ndataset);
      zone.bcs.push_back(std::string(name) + (ptset == CGNS_ENUMV(PointRange) ? " range" : " list " + std::to_string(npnts)));
    }
    zone.nodes = std::size_t(zone.size[0]) * zone.size[1] * zone.size[2];
    zone.x.resize(zone.nodes);
    const cgsize_t lo[3] = {1, 1, 1};
    const cgsize_t hi[3] = {zone.size[0], zone.size[1], zone.size[2]};
    EXPECT_EQ(cg_coord_read(fn, 1, z, "CoordinateX", CGNS_ENUMV(RealDouble), lo, hi, zone.x.data()), CG_OK);
    zones.push_back(std::move(zone));
  }
  cg_close(fn);
  return zones;
}

void expect_cgnscheck_accepts(const fs::path& path) {
  const Command r = run("cgnscheck " + path.string());
  EXPECT_EQ(r.status, 0) << "cgnscheck (Debian cgns-convert, scripts/setup installs it): " << r.output;
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("ERROR"))) << r.output;
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("WARNING"))) << r.output;  // none either, so far
  EXPECT_THAT(r.output, HasSubstr("checking complete")) << r.output;
}

TEST(HexExportCgns, TwoBlocksSideBySide) {
  TempDir dir;
  const HexMesh mesh = two_blocks();
  const GeometryModel geometry = six_surfaces();
  const fs::path path = dir.path() / "part.cgns";
  ASSERT_TRUE(export_hex_mesh(path, {&mesh, nullptr, &geometry}).ok());
  expect_cgnscheck_accepts(path);
  const auto zones = read_cgns(path);
  ASSERT_EQ(zones.size(), 2u);
  for (int z = 0; z < 2; ++z) {
    EXPECT_EQ(zones[z].name, "block_" + std::to_string(z));
    EXPECT_EQ(zones[z].size, (std::array<cgsize_t, 9>{3, 4, 3, 2, 3, 2, 0, 0, 0}));
    ASSERT_EQ(zones[z].connections.size(), 1u);
    EXPECT_EQ(zones[z].connections[0].transform, (std::array<int, 3>{1, 2, 3}));
    EXPECT_EQ(zones[z].bcs.size(), 5u);
  }
  EXPECT_EQ(zones[0].connections[0].donor, "block_1");
  EXPECT_EQ(zones[0].connections[0].range, (std::array<cgsize_t, 6>{3, 1, 1, 3, 4, 3}));
  EXPECT_EQ(zones[0].connections[0].donor_range, (std::array<cgsize_t, 6>{1, 1, 1, 1, 4, 3}));
  EXPECT_EQ(zones[1].connections[0].donor, "block_0");
  EXPECT_EQ(zones[1].connections[0].range, (std::array<cgsize_t, 6>{1, 1, 1, 1, 4, 3}));
  EXPECT_THAT(zones[0].bcs, ::testing::ElementsAre("imin_surface_10 range", "jmin_surface_12 range",
                                                   "jmax_surface_13 range", "kmin_surface_14 range",
                                                   "kmax_surface_15 range"));
  // Coordinates in CGNS order (i fastest) are the block grid's nodes.
  for (int z = 0; z < 2; ++z)
    for (std::size_t i = 0; i < zones[z].nodes; ++i)
      EXPECT_EQ(zones[z].x[i], mesh.points[mesh.blocks[z].nodes[i]][0]);
}

TEST(HexExportCgns, RotatedBlocksGetASignedPermutation) {
  TempDir dir;
  const fs::path path = dir.path() / "rotated.cgns";
  const HexMesh rotated = rotated_blocks();
  ASSERT_TRUE(write_hex_cgns(path, rotated, nullptr).ok());
  expect_cgnscheck_accepts(path);
  auto zones = read_cgns(path);
  ASSERT_EQ(zones.size(), 2u);
  EXPECT_EQ(zones[1].size, (std::array<cgsize_t, 9>{4, 3, 3, 3, 2, 2, 0, 0, 0}));
  ASSERT_EQ(zones[0].connections.size(), 1u);
  ASSERT_EQ(zones[1].connections.size(), 1u);
  // Block 0's +x is block 1's -j, +y its +i, +z its +k; and the inverse from block 1.
  EXPECT_EQ(zones[0].connections[0].transform, (std::array<int, 3>{-2, 1, 3}));
  EXPECT_EQ(zones[0].connections[0].range, (std::array<cgsize_t, 6>{3, 1, 1, 3, 4, 3}));
  EXPECT_EQ(zones[0].connections[0].donor_range, (std::array<cgsize_t, 6>{1, 3, 1, 4, 3, 3}));
  EXPECT_EQ(zones[1].connections[0].name, "jmax_to_block_0");
  EXPECT_EQ(zones[1].connections[0].transform, (std::array<int, 3>{2, -1, 3}));
  EXPECT_THAT(zones[1].bcs, ::testing::ElementsAre("imin_surface_2 range", "imax_surface_3 range",
                                                   "jmin_surface_1 range", "kmin_surface_4 range",
                                                   "kmax_surface_5 range"));

  const fs::path tilted_path = dir.path() / "tilted.cgns";
  ASSERT_TRUE(write_hex_cgns(tilted_path, tilted_blocks(), nullptr).ok());
  expect_cgnscheck_accepts(tilted_path);
  zones = read_cgns(tilted_path);
  ASSERT_EQ(zones.size(), 2u);
  ASSERT_EQ(zones[0].connections.size(), 1u);
  ASSERT_EQ(zones[1].connections.size(), 1u);
  EXPECT_EQ(zones[0].connections[0].transform, (std::array<int, 3>{-3, 2, 1}));
  EXPECT_EQ(zones[1].connections[0].transform, (std::array<int, 3>{3, 2, -1}));
}

TEST(HexExportCgns, AFaceOnTwoSurfacesGetsAPointListPerSurface) {
  TempDir dir;
  HexMesh mesh = two_blocks();
  // Block 0's x-min face: its lower row of quads (z < 1) moves to a seventh surface.
  for (BoundaryQuad& q : mesh.boundary) {
    bool low = true;
    for (std::uint32_t v : q.nodes) low = low && mesh.points[v][2] < 1.2;
    if (q.surface.value == 0 && low) q.surface = SurfaceId(6);
  }
  const fs::path path = dir.path() / "split.cgns";
  ASSERT_TRUE(write_hex_cgns(path, mesh, nullptr).ok());
  expect_cgnscheck_accepts(path);
  const auto zones = read_cgns(path);
  ASSERT_EQ(zones.size(), 2u);
  // 3 x 1 quads -> 4 x 2 vertices on surface 6; 3 x 1 -> 4 x 2 on surface 0.
  EXPECT_THAT(zones[0].bcs, ::testing::ElementsAre("imin_surface_0 list 8", "imin_surface_6 list 8",
                                                   "jmin_surface_2 range", "jmax_surface_3 range",
                                                   "kmin_surface_4 range", "kmax_surface_5 range"));
}

TEST(HexExportCgns, FacesWithTheSameCornersButOtherNodesAreAnError) {
  TempDir dir;
  HexMesh mesh = two_blocks();
  // Block 1's copy of the shared face's middle node becomes a node of its own.
  const std::uint32_t middle = mesh.blocks[1].nodes[0 + 3 * (2 + 4 * 1)];
  mesh.points.push_back(mesh.points[middle]);
  mesh.point_on.push_back(mesh.point_on[middle]);
  mesh.blocks[1].nodes[0 + 3 * (2 + 4 * 1)] = static_cast<std::uint32_t>(mesh.points.size() - 1);
  const fs::path path = dir.path() / "bad.cgns";
  const Status s = write_hex_cgns(path, mesh, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message, HasSubstr(path.string()));
  EXPECT_THAT(s.error().message, HasSubstr("block 0 face imax and block 1 face imin"));
  EXPECT_TRUE(files_in(dir.path()).empty());
}

// ---------------------------------------------------------------------------------------------
// export_hex_mesh: dispatch and errors.

TEST(HexExport, EveryFormatIsDeterministic) {
  TempDir dir;
  const HexMesh mesh = rotated_blocks();
  const std::vector<double> sj = scaled_jacobians(mesh);
  for (const std::string ext : {".vtu", ".msh", ".mesh", ".exo"}) {
    const fs::path a = dir.path() / ("a" + ext), b = dir.path() / ("b" + ext);
    ASSERT_TRUE(export_hex_mesh(a, {&mesh, &sj, nullptr}).ok()) << ext;
    ASSERT_TRUE(export_hex_mesh(b, {&mesh, &sj, nullptr}).ok()) << ext;
    EXPECT_EQ(read_all(a), read_all(b)) << ext;
  }
  // The extension is matched without case.
  EXPECT_TRUE(export_hex_mesh(dir.path() / "upper.VTU", {&mesh, &sj, nullptr}).ok());
  EXPECT_TRUE(fs::exists(dir.path() / "upper.VTU"));
}

TEST(HexExport, UnknownExtensionListsTheKnownOnesAndWritesNothing) {
  TempDir dir;
  const HexMesh mesh = two_blocks();
  for (const std::string name : {"part.stl", "part", "part.vtk"}) {
    const fs::path path = dir.path() / name;
    const Status s = export_hex_mesh(path, {&mesh, nullptr, nullptr});
    ASSERT_FALSE(s.ok()) << name;
    EXPECT_EQ(s.error().kind, ErrorKind::input);
    EXPECT_THAT(s.error().message, HasSubstr(path.string()));
    EXPECT_THAT(s.error().message, HasSubstr(".vtu .msh .mesh .cgns"));
  }
  EXPECT_TRUE(files_in(dir.path()).empty());
}

TEST(HexExport, UnwritablePathsAreErrorsNamingThePathAndLeaveNoFile) {
  TempDir dir;
  const HexMesh mesh = two_blocks();
  fs::create_directories(dir.path() / "folder.vtu");
  for (const std::string ext : {".vtu", ".msh", ".mesh", ".cgns", ".exo"}) {
    const fs::path path = dir.path() / "missing" / ("part" + ext);
    const Status s = export_hex_mesh(path, {&mesh, nullptr, nullptr});
    ASSERT_FALSE(s.ok()) << ext;
    EXPECT_THAT(s.error().message, HasSubstr(path.string()));
  }
  const fs::path folder = dir.path() / "folder.vtu";
  const Status s = export_hex_mesh(folder, {&mesh, nullptr, nullptr});
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message, HasSubstr(folder.string()));
  EXPECT_EQ(files_in(dir.path()), std::vector<std::string>{"folder.vtu"});
  EXPECT_TRUE(fs::is_empty(folder));
}

TEST(HexExport, InconsistentMeshesAreErrorsInEveryFormat) {
  TempDir dir;
  HexMesh mesh = two_blocks();
  mesh.hexes[3][5] = 1000;
  for (const std::string ext : {".vtu", ".msh", ".mesh", ".cgns", ".exo"}) {
    const fs::path path = dir.path() / ("part" + ext);
    const Status s = export_hex_mesh(path, {&mesh, nullptr, nullptr});
    ASSERT_FALSE(s.ok()) << ext;
    EXPECT_THAT(s.error().message, HasSubstr(path.string()));
    EXPECT_THAT(s.error().message, HasSubstr("hex 3 uses node 1000"));
  }
  EXPECT_FALSE(export_hex_mesh(dir.path() / "x.vtu", {nullptr, nullptr, nullptr}).ok());
  EXPECT_TRUE(files_in(dir.path()).empty());
}

TEST(HexExport, AnEmptyMeshWritesEmptyFiles) {
  TempDir dir;
  const HexMesh mesh;
  for (const std::string ext : {".vtu", ".msh", ".mesh", ".cgns"})
    EXPECT_TRUE(export_hex_mesh(dir.path() / ("empty" + ext), {&mesh, nullptr, nullptr}).ok()) << ext;
  const auto keys = vtk_check(dir, dir.path() / "empty.vtu");
  EXPECT_EQ(keys.at("cells"), "0");
}

// ---------------------------------------------------------------------------------------------
// Exodus II, read back with libexodusii itself (VTK's reader checks it in python/tests).

struct ExodusFile {
  int id = -1;
  explicit ExodusFile(const fs::path& path) {
    int cpu = 8, io = 0;
    float version = 0;
    id = ex_open(path.c_str(), EX_READ, &cpu, &io, &version);
  }
  ~ExodusFile() {
    if (id >= 0) ex_close(id);
  }
};

// The lattice's curves: one per lattice edge line, as the surfaces of lattice_mesh see it; every
// node on two or three box faces is on curve 0 or vertex 0 (lattice_mesh classifies them so).
GeometryModel one_curve_geometry() {
  GeometryModel g = six_surfaces();
  g.vertices.resize(1);
  g.curves.resize(1);
  g.curves[0].vertices = {GeomVertexId(0)};
  g.curves[0].source_tag = 7;
  g.vertices[0].curves = {CurveId(0)};
  return g;
}

TEST(HexExportExodus, ReadsBackBlocksSideSetsNodeSetsAndQuality) {
  TempDir dir;
  const HexMesh mesh = rotated_blocks();
  const std::vector<double> sj = scaled_jacobians(mesh);
  const GeometryModel geometry = one_curve_geometry();
  const fs::path path = dir.path() / "part.exo";
  ASSERT_TRUE(export_hex_mesh(path, {&mesh, &sj, &geometry}).ok());
  EXPECT_EQ(files_in(dir.path()), std::vector<std::string>{"part.exo"});
  ExodusFile file(path);
  ASSERT_GE(file.id, 0);
  char title[MAX_LINE_LENGTH + 1] = {};
  int dim = 0, nodes = 0, elements = 0, blocks = 0, node_sets = 0, side_sets = 0;
  ASSERT_GE(ex_get_init(file.id, title, &dim, &nodes, &elements, &blocks, &node_sets, &side_sets), 0);
  EXPECT_EQ(dim, 3);
  EXPECT_EQ(std::size_t(nodes), mesh.points.size());
  EXPECT_EQ(std::size_t(elements), mesh.hexes.size());
  EXPECT_EQ(blocks, 2);
  EXPECT_EQ(side_sets, 6);
  EXPECT_EQ(node_sets, 1);
  std::vector<double> x(nodes), y(nodes), z(nodes);
  ASSERT_GE(ex_get_coord(file.id, x.data(), y.data(), z.data()), 0);
  for (int p = 0; p < nodes; ++p) {
    EXPECT_EQ(x[p], mesh.points[p][0]);
    EXPECT_EQ(y[p], mesh.points[p][1]);
    EXPECT_EQ(z[p], mesh.points[p][2]);
  }
  std::vector<int> element_map(elements);
  ASSERT_GE(ex_get_id_map(file.id, EX_ELEM_MAP, element_map.data()), 0);
  std::vector<int> block_ids(blocks);
  ASSERT_GE(ex_get_ids(file.id, EX_ELEM_BLOCK, block_ids.data()), 0);
  EXPECT_EQ(block_ids, (std::vector<int>{1, 2}));
  int element = 0;
  for (int b = 0; b < blocks; ++b) {
    char type[MAX_STR_LENGTH + 1] = {}, name[MAX_STR_LENGTH + 1] = {};
    int count = 0, per = 0, edges = 0, faces = 0, attributes = 0;
    ASSERT_GE(ex_get_block(file.id, EX_ELEM_BLOCK, block_ids[b], type, &count, &per, &edges, &faces, &attributes), 0);
    ASSERT_GE(ex_get_name(file.id, EX_ELEM_BLOCK, block_ids[b], name), 0);
    EXPECT_STREQ(type, "HEX8");
    EXPECT_EQ(std::string(name), "block_" + std::to_string(b));
    EXPECT_EQ(count, 12);
    EXPECT_EQ(per, 8);
    std::vector<int> connectivity(std::size_t(count) * 8);
    ASSERT_GE(ex_get_conn(file.id, EX_ELEM_BLOCK, block_ids[b], connectivity.data(), nullptr, nullptr), 0);
    std::vector<double> values(count);
    ASSERT_GE(ex_get_var(file.id, 1, EX_ELEM_BLOCK, 1, block_ids[b], count, values.data()), 0);
    for (int e = 0; e < count; ++e, ++element) {
      const std::uint32_t h = std::uint32_t(element_map[element] - 1);
      ASSERT_LT(h, mesh.hexes.size());
      EXPECT_EQ(mesh.hex_block[h], std::uint32_t(b));
      for (int k = 0; k < 8; ++k) EXPECT_EQ(std::uint32_t(connectivity[8 * e + k] - 1), mesh.hexes[h][k]);
      EXPECT_EQ(values[e], sj[h]);
    }
  }
  // Side sets: each boundary quad once, on its surface, as the hex side with its corners.
  constexpr int kSides[6][4] = {{0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {0, 4, 7, 3}, {0, 3, 2, 1}, {4, 5, 6, 7}};
  std::vector<int> set_ids(side_sets);
  ASSERT_GE(ex_get_ids(file.id, EX_SIDE_SET, set_ids.data()), 0);
  EXPECT_EQ(set_ids, (std::vector<int>{1, 2, 3, 4, 5, 6}));
  std::set<std::array<std::uint32_t, 4>> quads;
  for (const BoundaryQuad& q : mesh.boundary) {
    auto key = q.nodes;
    std::sort(key.begin(), key.end());
    quads.insert(key);
  }
  std::size_t sides_read = 0;
  for (int s = 0; s < side_sets; ++s) {
    char name[MAX_STR_LENGTH + 1] = {};
    ASSERT_GE(ex_get_name(file.id, EX_SIDE_SET, set_ids[s], name), 0);
    EXPECT_EQ(std::string(name), "surface_" + std::to_string(10 + s));
    int count = 0, factors = 0;
    ASSERT_GE(ex_get_set_param(file.id, EX_SIDE_SET, set_ids[s], &count, &factors), 0);
    const auto expected = std::count_if(mesh.boundary.begin(), mesh.boundary.end(),
                                        [&](const BoundaryQuad& q) { return q.surface.value == std::uint32_t(s); });
    EXPECT_EQ(count, expected);
    std::vector<int> elements(count), sides(count);
    ASSERT_GE(ex_get_set(file.id, EX_SIDE_SET, set_ids[s], elements.data(), sides.data()), 0);
    for (int k = 0; k < count; ++k) {
      const auto& hex = mesh.hexes[element_map[elements[k] - 1] - 1];
      ASSERT_GE(sides[k], 1);
      ASSERT_LE(sides[k], 6);
      std::array<std::uint32_t, 4> key;
      for (int c = 0; c < 4; ++c) key[c] = hex[kSides[sides[k] - 1][c]];
      std::sort(key.begin(), key.end());
      EXPECT_EQ(quads.erase(key), 1u) << "side set " << set_ids[s] << " entry " << k;
      ++sides_read;
    }
  }
  EXPECT_EQ(sides_read, mesh.boundary.size());
  EXPECT_TRUE(quads.empty());
  // The node set of curve 0 (tag 7): the nodes on the curve and on its vertex.
  int ns_id = 0, count = 0, factors = 0;
  ASSERT_GE(ex_get_ids(file.id, EX_NODE_SET, &ns_id), 0);
  EXPECT_EQ(ns_id, 1);
  char name[MAX_STR_LENGTH + 1] = {};
  ASSERT_GE(ex_get_name(file.id, EX_NODE_SET, ns_id, name), 0);
  EXPECT_STREQ(name, "curve_7");
  ASSERT_GE(ex_get_set_param(file.id, EX_NODE_SET, ns_id, &count, &factors), 0);
  std::vector<int> set_nodes(count);
  ASSERT_GE(ex_get_set(file.id, EX_NODE_SET, ns_id, set_nodes.data(), nullptr), 0);
  std::vector<int> expected;
  for (std::size_t p = 0; p < mesh.point_on.size(); ++p)
    if (mesh.point_on[p].dim <= 1) expected.push_back(int(p + 1));
  EXPECT_EQ(set_nodes, expected);
  EXPECT_EQ(expected.size(), 4u * (5 + 4 + 3) - 16);  // the box's 12 edges share its 8 corners
}

TEST(HexExportExodus, WithoutGeometryOrQualityThereAreNoNodeSetsNorVariables) {
  TempDir dir;
  const HexMesh mesh = two_blocks();
  const fs::path path = dir.path() / "part.EXO";
  ASSERT_TRUE(export_hex_mesh(path, {&mesh, nullptr, nullptr}).ok());
  ExodusFile file(path);
  ASSERT_GE(file.id, 0);
  EXPECT_EQ(ex_inquire_int(file.id, EX_INQ_NODE_SETS), 0);
  EXPECT_EQ(ex_inquire_int(file.id, EX_INQ_SIDE_SETS), 6);
  EXPECT_EQ(ex_inquire_int(file.id, EX_INQ_TIME), 0);
  char name[MAX_STR_LENGTH + 1] = {};
  ASSERT_GE(ex_get_name(file.id, EX_SIDE_SET, 1, name), 0);
  EXPECT_STREQ(name, "surface_0");
}

TEST(HexExportExodus, AnExistingFileIsReplacedAndALinkIsNotWrittenThrough) {
  TempDir dir;
  const HexMesh mesh = two_blocks();
  const fs::path victim = dir.path() / "victim.txt";
  std::ofstream(victim) << "keep";
  const fs::path path = dir.path() / "part.exo";
  fs::create_symlink(victim, path);
  ASSERT_TRUE(export_hex_mesh(path, {&mesh, nullptr, nullptr}).ok());
  EXPECT_EQ(read_all(victim), "keep");
  EXPECT_FALSE(fs::is_symlink(path));
  ExodusFile file(path);
  EXPECT_GE(file.id, 0);
  EXPECT_EQ(files_in(dir.path()), (std::vector<std::string>{"part.exo", "victim.txt"}));
}

}  // namespace
}  // namespace dualblock
