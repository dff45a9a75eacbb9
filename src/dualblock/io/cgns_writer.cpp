#include "dualblock/io/cgns_writer.h"

#include "dualblock/io/atomic_write.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include <cgnslib.h>
#include <dlfcn.h>
#include <fmt/format.h>

#include "dualblock/io/export_hex_mesh.h"

namespace dualblock {

namespace {

using Index = std::array<long, 3>;  // a grid point (i, j, k), 0-based
using Quad = std::array<std::uint32_t, 4>;

const char* const kFaceNames[6] = {"imin", "imax", "jmin", "jmax", "kmin", "kmax"};

std::uint32_t grid_node(const HexBlockGrid& g, const Index& p) {
  return g.nodes[p[0] + (g.cells[0] + 1) * (p[1] + std::size_t(g.cells[1] + 1) * p[2])];
}

// A block face: normal axis n = face / 2 at its min (even) or max (odd) side; in-plane axes
// a1 < a2. corner(s, t) is the grid point s * cells[a1] along a1 and t * cells[a2] along a2.
struct Face {
  int n, side, a1, a2;
  explicit Face(int face) : n(face / 2), side(face % 2), a1(n == 0 ? 1 : 0), a2(n == 2 ? 1 : 2) {}
  Index point(const HexBlockGrid& g, long u, long v) const {
    Index p{};
    p[n] = side ? g.cells[n] : 0;
    p[a1] = u;
    p[a2] = v;
    return p;
  }
  Index corner(const HexBlockGrid& g, int s, int t) const { return point(g, s ? g.cells[a1] : 0, t ? g.cells[a2] : 0); }
};

Quad sorted_quad(Quad q) {
  std::sort(q.begin(), q.end());
  return q;
}

struct QuadHash {
  std::size_t operator()(const Quad& q) const {
    std::size_t h = 0;
    for (std::uint32_t v : q) h = h * 0x9E3779B97F4A7C15ull + v;
    return h;
  }
};

struct Connection {
  std::uint32_t block, face, donor, donor_face;
  std::array<cgsize_t, 6> range, donor_range;
  std::array<int, 3> transform;
};

// The connection from (b, fb) to (d, fd), which have the same corner nodes; an error text when
// the faces do not match node for node.
std::string connect(const HexMesh& mesh, std::uint32_t b, int fb, std::uint32_t d, int fd, Connection& c) {
  const HexBlockGrid& g = mesh.blocks[b];
  const HexBlockGrid& h = mesh.blocks[d];
  const Face f(fb), e(fd);
  // Where a node of f's corners is among e's corners.
  const auto donor_corner = [&](std::uint32_t node, Index& at) {
    int found = 0;
    for (int s = 0; s < 2; ++s)
      for (int t = 0; t < 2; ++t)
        if (grid_node(h, e.corner(h, s, t)) == node) at = e.corner(h, s, t), ++found;
    return found == 1;
  };
  Index o{}, p1{}, p2{};
  if (!donor_corner(grid_node(g, f.corner(g, 0, 0)), o) || !donor_corner(grid_node(g, f.corner(g, 1, 0)), p1) ||
      !donor_corner(grid_node(g, f.corner(g, 0, 1)), p2))
    return "their corners are degenerate";
  c.transform = {0, 0, 0};
  std::array<int, 3> dir{};  // donor axis (signed, 1-based) of f's a1 and a2
  for (int which = 0; which < 2; ++which) {
    const Index& p = which == 0 ? p1 : p2;
    int axis = -1;
    for (int k = 0; k < 3; ++k)
      if (p[k] != o[k]) axis = axis < 0 ? k : 3;
    if (axis < 0 || axis > 2 || axis == e.n) return "their corners do not map axis to axis";
    dir[which] = (p[axis] > o[axis] ? 1 : -1) * (axis + 1);
  }
  c.transform[f.a1] = dir[0];
  c.transform[f.a2] = dir[1];
  // Leaving this zone through f enters the donor through e.
  c.transform[f.n] = (e.n + 1) * (f.side ? 1 : -1) * (e.side ? -1 : 1);
  const auto donor_point = [&](long u, long v) {
    Index q = o;
    q[std::abs(dir[0]) - 1] += (dir[0] > 0 ? u : -u);
    q[std::abs(dir[1]) - 1] += (dir[1] > 0 ? v : -v);
    return q;
  };
  for (long v = 0; v <= g.cells[f.a2]; ++v)
    for (long u = 0; u <= g.cells[f.a1]; ++u) {
      const Index q = donor_point(u, v);
      for (int k = 0; k < 3; ++k)
        if (q[k] < 0 || q[k] > h.cells[k]) return "their grids have different sizes";
      if (grid_node(h, q) != grid_node(g, f.point(g, u, v))) return "their nodes differ inside the face";
    }
  const Index begin = f.corner(g, 0, 0), end = f.corner(g, 1, 1);
  const Index dbegin = o, dend = donor_point(g.cells[f.a1], g.cells[f.a2]);
  for (int k = 0; k < 3; ++k) {
    c.range[k] = begin[k] + 1, c.range[3 + k] = end[k] + 1;
    c.donor_range[k] = dbegin[k] + 1, c.donor_range[3 + k] = dend[k] + 1;
  }
  c.block = b, c.face = fb, c.donor = d, c.donor_face = fd;
  return {};
}

// One BC: a block face's quads on one surface.
struct Patch {
  std::uint32_t face = 0;
  std::uint32_t surface = 0;  // SurfaceId value (invalid: unassigned)
  bool whole_face = false;
  std::vector<cgsize_t> points;  // PointRange (6) or vertex PointList (3 per point), 1-based
};

std::vector<Patch> face_patches(const HexMesh& mesh, std::uint32_t b, int fb,
                                const std::unordered_map<Quad, std::uint32_t, QuadHash>& quad_surface) {
  const HexBlockGrid& g = mesh.blocks[b];
  const Face f(fb);
  std::map<std::uint32_t, std::vector<std::array<long, 2>>> cells_of;  // surface -> face cells
  std::size_t total = 0;
  for (long v = 0; v < g.cells[f.a2]; ++v)
    for (long u = 0; u < g.cells[f.a1]; ++u) {
      const Quad q = sorted_quad({grid_node(g, f.point(g, u, v)), grid_node(g, f.point(g, u + 1, v)),
                                  grid_node(g, f.point(g, u + 1, v + 1)), grid_node(g, f.point(g, u, v + 1))});
      const auto it = quad_surface.find(q);
      if (it == quad_surface.end()) continue;
      cells_of[it->second].push_back({u, v});
      ++total;
    }
  std::vector<Patch> patches;
  const std::size_t face_cells = std::size_t(g.cells[f.a1]) * g.cells[f.a2];
  for (auto& [surface, cells] : cells_of) {
    Patch p;
    p.face = fb;
    p.surface = surface;
    p.whole_face = cells.size() == face_cells && total == face_cells;
    if (p.whole_face) {
      const Index lo = f.corner(g, 0, 0), hi = f.corner(g, 1, 1);
      for (int k = 0; k < 3; ++k) p.points.push_back(lo[k] + 1);
      for (int k = 0; k < 3; ++k) p.points.push_back(hi[k] + 1);
    } else {
      // The vertices of the surface's cells, once each, in grid order.
      std::vector<std::array<long, 2>> vertices;
      for (const auto& c : cells)
        for (int s = 0; s < 2; ++s)
          for (int t = 0; t < 2; ++t) vertices.push_back({c[1] + t, c[0] + s});
      std::sort(vertices.begin(), vertices.end());
      vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
      for (const auto& vu : vertices) {
        const Index at = f.point(g, vu[1], vu[0]);
        for (int k = 0; k < 3; ++k) p.points.push_back(at[k] + 1);
      }
    }
    patches.push_back(std::move(p));
  }
  return patches;
}

std::mutex& cgns_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

namespace {
// After a failed write (a full disk) HDF5 keeps the file open, and its exit handler then crashes
// closing it (SIGSEGV after the error was reported). Its exit handler is turned off before HDF5
// starts; every file this writer opens is closed by it anyway. Found at run time (libhdf5 comes
// with libcgns; its headers are not needed).
void skip_hdf5_exit_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    using Fn = int (*)();
    if (auto fn = reinterpret_cast<Fn>(::dlsym(RTLD_DEFAULT, "H5dont_atexit"))) fn();
  });
}
}  // namespace

Status write_hex_cgns(const std::filesystem::path& path, const HexMesh& mesh, const GeometryModel* geometry) {
  if (Status s = check_hex_mesh(path, mesh); !s) return s;
  const auto fail = [&](const std::string& what) { return internal_error(path.string() + ": " + what); };
  if (!mesh.hexes.empty() && mesh.blocks.empty()) return fail("the hex mesh has no block grids");
  const std::size_t nb = mesh.blocks.size();
  for (std::size_t b = 0; b < nb; ++b)
    for (std::uint32_t c : mesh.blocks[b].cells)
      if (c >= static_cast<std::uint32_t>(std::numeric_limits<cgsize_t>::max()))
        return fail(fmt::format("block {} is too large for this libcgns", b));

  // Faces with the same corner nodes are the same face.
  std::map<Quad, std::vector<std::pair<std::uint32_t, int>>> faces;
  for (std::uint32_t b = 0; b < nb; ++b)
    for (int fb = 0; fb < 6; ++fb) {
      const HexBlockGrid& g = mesh.blocks[b];
      const Face f(fb);
      faces[sorted_quad({grid_node(g, f.corner(g, 0, 0)), grid_node(g, f.corner(g, 1, 0)),
                         grid_node(g, f.corner(g, 1, 1)), grid_node(g, f.corner(g, 0, 1))})]
          .push_back({b, fb});
    }
  std::vector<std::vector<Connection>> connections(nb);
  std::vector<std::array<bool, 6>> connected(nb, {false, false, false, false, false, false});
  for (const auto& [corners, sides] : faces) {
    if (sides.size() == 1) continue;
    if (sides.size() > 2)
      return fail(fmt::format("{} block faces share the corners of block {} face {}", sides.size(), sides[0].first,
                              kFaceNames[sides[0].second]));
    for (int k = 0; k < 2; ++k) {
      const auto [b, fb] = sides[k];
      const auto [d, fd] = sides[1 - k];
      Connection c;
      if (std::string why = connect(mesh, b, fb, d, fd, c); !why.empty())
        return fail(fmt::format("block {} face {} and block {} face {} have the same corners but {}", b,
                                kFaceNames[fb], d, kFaceNames[fd], why));
      connections[b].push_back(c);
      connected[b][fb] = true;
    }
  }
  for (auto& list : connections)
    std::sort(list.begin(), list.end(), [](const Connection& x, const Connection& y) { return x.face < y.face; });

  std::unordered_map<Quad, std::uint32_t, QuadHash> quad_surface;
  quad_surface.reserve(mesh.boundary.size());
  for (const BoundaryQuad& q : mesh.boundary) quad_surface.emplace(sorted_quad(q.nodes), q.surface.value);
  std::vector<std::vector<Patch>> patches(nb);
  std::vector<std::uint32_t> families;
  for (std::uint32_t b = 0; b < nb; ++b)
    for (int fb = 0; fb < 6; ++fb) {
      if (connected[b][fb]) continue;
      for (Patch& p : face_patches(mesh, b, fb, quad_surface)) {
        families.push_back(p.surface);
        patches[b].push_back(std::move(p));
      }
    }
  std::sort(families.begin(), families.end());
  families.erase(std::unique(families.begin(), families.end()), families.end());

  const std::lock_guard<std::mutex> lock(cgns_mutex());
  // HDF5 opens the file by name: it is made in a private folder where no link can be placed.
  auto private_dir = PrivateTempDir::create_beside(path);
  if (!private_dir) return private_dir.error();
  const std::filesystem::path tmp = private_dir->path() / "mesh.cgns";
  int fn = -1;
  const auto cg_fail = [&](const char* what) {
    const std::string reason = cg_get_error();
    if (fn >= 0) cg_close(fn);
    fn = -1;
    std::remove(tmp.c_str());
    return input_error(fmt::format("{}: cannot write CGNS ({}): {}", path.string(), what, reason));
  };
  skip_hdf5_exit_handler();
  if (cg_set_file_type(CG_FILE_HDF5) != CG_OK) return cg_fail("HDF5 backend");
  if (cg_open(tmp.c_str(), CG_MODE_WRITE, &fn) != CG_OK) {
    fn = -1;
    return cg_fail("open");
  }
  int base = 0;
  if (cg_base_write(fn, "Base", 3, 3, &base) != CG_OK) return cg_fail("base");
  // Lengths are in the part's units, which the mesh does not know.
  if (cg_goto(fn, base, "end") != CG_OK || cg_dataclass_write(CGNS_ENUMV(NormalizedByUnknownDimensional)) != CG_OK)
    return cg_fail("data class");
  for (std::uint32_t s : families) {
    int family = 0, fambc = 0;
    if (cg_family_write(fn, base, hex_surface_name(SurfaceId(s), geometry).c_str(), &family) != CG_OK)
      return cg_fail("family");
    if (cg_fambc_write(fn, base, family, "FamBC", CGNS_ENUMV(BCTypeUserDefined), &fambc) != CG_OK)
      return cg_fail("family BC");
  }
  std::vector<double> coords;
  for (std::uint32_t b = 0; b < nb; ++b) {
    const HexBlockGrid& g = mesh.blocks[b];
    const std::string name = fmt::format("block_{}", b);
    const cgsize_t size[9] = {cgsize_t(g.cells[0] + 1), cgsize_t(g.cells[1] + 1), cgsize_t(g.cells[2] + 1),
                              cgsize_t(g.cells[0]),     cgsize_t(g.cells[1]),     cgsize_t(g.cells[2]),
                              0,                        0,                        0};
    int zone = 0;
    if (cg_zone_write(fn, base, name.c_str(), size, CGNS_ENUMV(Structured), &zone) != CG_OK) return cg_fail("zone");
    // CGNS stores i fastest, as HexBlockGrid does.
    const char* coord_names[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
    for (int k = 0; k < 3; ++k) {
      coords.resize(g.nodes.size());
      for (std::size_t i = 0; i < g.nodes.size(); ++i) coords[i] = mesh.points[g.nodes[i]][k];
      int c = 0;
      if (cg_coord_write(fn, base, zone, CGNS_ENUMV(RealDouble), coord_names[k], coords.data(), &c) != CG_OK)
        return cg_fail("coordinates");
      const float length[5] = {0, 1, 0, 0, 0};  // mass, length, time, temperature, angle
      if (cg_goto(fn, base, "Zone_t", zone, "GridCoordinates", 0, "DataArray_t", c, "end") != CG_OK ||
          cg_exponents_write(CGNS_ENUMV(RealSingle), length) != CG_OK)
        return cg_fail("coordinate exponents");
    }
    for (const Connection& c : connections[b]) {
      const std::string cname = fmt::format("{}_to_block_{}", kFaceNames[c.face], c.donor);
      const std::string donor = fmt::format("block_{}", c.donor);
      int id = 0;
      if (cg_1to1_write(fn, base, zone, cname.c_str(), donor.c_str(), c.range.data(), c.donor_range.data(),
                        c.transform.data(), &id) != CG_OK)
        return cg_fail("1-to-1 connection");
    }
    for (const Patch& p : patches[b]) {
      const std::string family = hex_surface_name(SurfaceId(p.surface), geometry);
      const std::string bname = fmt::format("{}_{}", kFaceNames[p.face], family);
      int bc = 0;
      const cgsize_t n = p.whole_face ? 2 : cgsize_t(p.points.size() / 3);
      if (cg_boco_write(fn, base, zone, bname.c_str(), CGNS_ENUMV(FamilySpecified),
                        p.whole_face ? CGNS_ENUMV(PointRange) : CGNS_ENUMV(PointList), n, p.points.data(),
                        &bc) != CG_OK)
        return cg_fail("boundary condition");
      if (cg_goto(fn, base, "Zone_t", zone, "ZoneBC_t", 1, "BC_t", bc, "end") != CG_OK ||
          cg_famname_write(family.c_str()) != CG_OK)
        return cg_fail("boundary family");
    }
  }
  const int closed = cg_close(fn);
  fn = -1;
  if (closed != CG_OK) return cg_fail("close");
  return sync_and_rename(tmp, path);
}

}  // namespace dualblock
