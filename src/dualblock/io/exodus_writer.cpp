#include "dualblock/io/exodus_writer.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include <exodusII.h>
#include <fmt/format.h>

#include "dualblock/io/atomic_write.h"
#include "dualblock/io/export_hex_mesh.h"

namespace dualblock {

namespace {

// Exodus's sides of a HEX8 (1-based side s at kSides[s - 1]), as 0-based corners in VTK order.
constexpr int kSides[6][4] = {{0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {0, 4, 7, 3}, {0, 3, 2, 1}, {4, 5, 6, 7}};

// The Exodus side of `hex` whose corners are `quad`'s; 0 when none is.
int side_of(const std::array<std::uint32_t, 8>& hex, std::array<std::uint32_t, 4> quad) {
  std::sort(quad.begin(), quad.end());
  for (int s = 0; s < 6; ++s) {
    std::array<std::uint32_t, 4> side;
    for (int k = 0; k < 4; ++k) side[k] = hex[kSides[s][k]];
    std::sort(side.begin(), side.end());
    if (side == quad) return s + 1;
  }
  return 0;
}

std::mutex& exodus_mutex() {
  static std::mutex m;
  return m;
}

// Names as Exodus wants them: an array of writable C strings of at most MAX_STR_LENGTH characters.
struct NameArray {
  std::vector<std::string> text;
  std::vector<char*> pointers;
  explicit NameArray(std::vector<std::string> names) : text(std::move(names)) {
    for (std::string& s : text) {
      if (s.size() > MAX_STR_LENGTH) s.resize(MAX_STR_LENGTH);
      pointers.push_back(s.data());
    }
  }
  char** data() { return pointers.data(); }
};

struct SideSet {
  std::string name;
  std::vector<int> elements, sides;
};

struct NodeSet {
  std::string name;
  std::vector<int> nodes;
};

std::string curve_name(std::size_t c, const GeometryModel& geometry) {
  const int tag = geometry.curves[c].source_tag;
  return fmt::format("curve_{}", tag >= 0 ? static_cast<long>(tag) : static_cast<long>(c));
}

// Per curve (1-based node ids): nodes on it and on its end vertices.
std::vector<NodeSet> curve_node_sets(const HexMesh& mesh, const GeometryModel& geometry) {
  std::vector<NodeSet> sets(geometry.curves.size());
  std::vector<std::vector<std::uint32_t>> curves_of_vertex(geometry.vertices.size());
  for (std::size_t c = 0; c < geometry.curves.size(); ++c) {
    sets[c].name = curve_name(c, geometry);
    for (GeomVertexId v : geometry.curves[c].vertices)
      if (v.index() < curves_of_vertex.size()) curves_of_vertex[v.index()].push_back(static_cast<std::uint32_t>(c));
  }
  for (std::size_t p = 0; p < mesh.point_on.size(); ++p) {
    const Classification& on = mesh.point_on[p];
    const int id = static_cast<int>(p + 1);
    if (on.dim == 1 && on.id < sets.size()) sets[on.id].nodes.push_back(id);
    if (on.dim == 0 && on.id < curves_of_vertex.size())
      for (std::uint32_t c : curves_of_vertex[on.id]) sets[c].nodes.push_back(id);
  }
  return sets;  // in point order: sorted
}

}  // namespace

Status write_hex_exodus(const std::filesystem::path& path, const HexMesh& mesh, const GeometryModel* geometry,
                        const std::vector<double>* scaled_jacobian) {
  if (Status s = check_hex_mesh(path, mesh); !s) return s;
  const auto fail = [&](const std::string& what) { return internal_error(path.string() + ": " + what); };
  const std::size_t np = mesh.points.size(), nh = mesh.hexes.size();
  if (np >= std::size_t(INT_MAX) || nh >= std::size_t(INT_MAX) || mesh.boundary.size() >= std::size_t(INT_MAX))
    return input_error(fmt::format("{}: cannot write Exodus: {} nodes and {} hexes exceed its 32-bit ids",
                                   path.string(), np, nh));
  if (scaled_jacobian && scaled_jacobian->size() != nh)
    return fail(fmt::format("{} scaled Jacobians for {} hexes", scaled_jacobian->size(), nh));

  // Elements grouped by block, each block's hexes in mesh order.
  std::size_t nb = mesh.blocks.size();
  for (std::uint32_t b : mesh.hex_block) nb = std::max<std::size_t>(nb, std::size_t(b) + 1);
  std::vector<std::vector<std::uint32_t>> block_hexes(nb);
  for (std::uint32_t h = 0; h < nh; ++h) block_hexes[mesh.hex_block[h]].push_back(h);
  std::vector<int> element_of(nh), element_map;  // hex -> 1-based element; element -> hex + 1
  element_map.reserve(nh);
  for (const auto& hexes : block_hexes)
    for (std::uint32_t h : hexes) {
      element_map.push_back(static_cast<int>(h + 1));
      element_of[h] = static_cast<int>(element_map.size());
    }

  // Side sets by surface, in the order of mesh.boundary; unassigned quads last.
  const std::size_t ns = geometry ? geometry->surfaces.size() : 0;
  std::size_t surface_count = ns;
  for (const BoundaryQuad& q : mesh.boundary)
    if (q.surface.valid()) surface_count = std::max<std::size_t>(surface_count, q.surface.index() + 1);
  std::vector<SideSet> by_surface(surface_count + 1);
  for (const BoundaryQuad& q : mesh.boundary) {
    const int side = side_of(mesh.hexes[q.hex], q.nodes);
    if (side == 0) return fail(fmt::format("boundary quad of hex {} is none of its faces", q.hex));
    SideSet& set = by_surface[q.surface.valid() ? q.surface.index() : surface_count];
    set.elements.push_back(element_of[q.hex]);
    set.sides.push_back(side);
  }
  std::vector<int> side_set_ids;
  std::vector<SideSet> side_sets;
  for (std::size_t s = 0; s <= surface_count; ++s) {
    if (by_surface[s].elements.empty()) continue;
    by_surface[s].name =
        hex_surface_name(s < surface_count ? SurfaceId(static_cast<std::uint32_t>(s)) : SurfaceId(), geometry);
    side_set_ids.push_back(static_cast<int>(s + 1));
    side_sets.push_back(std::move(by_surface[s]));
  }
  std::vector<NodeSet> node_sets;
  std::vector<int> node_set_ids;
  if (geometry && mesh.point_on.size() == np) {
    std::vector<NodeSet> all = curve_node_sets(mesh, *geometry);
    for (std::size_t c = 0; c < all.size(); ++c)
      if (!all[c].nodes.empty()) {
        node_set_ids.push_back(static_cast<int>(c + 1));
        node_sets.push_back(std::move(all[c]));
      }
  }

  const std::lock_guard<std::mutex> lock(exodus_mutex());
  // netCDF opens the file by name: it is made in a private folder where no link can be placed.
  auto private_dir = PrivateTempDir::create_beside(path);
  if (!private_dir) return private_dir.error();
  const std::filesystem::path tmp = private_dir->path() / "mesh.exo";
  ex_opts(0);  // no messages on stderr and no abort: errors are read back with ex_get_err
  int exo = -1;
  const auto ex_fail = [&](const char* what) {
    const char *msg = nullptr, *func = nullptr;
    int code = 0;
    ex_get_err(&msg, &func, &code);
    if (exo >= 0) ex_close(exo);
    exo = -1;
    std::remove(tmp.c_str());
    return input_error(fmt::format("{}: cannot write Exodus ({}): {}", path.string(), what,
                                   msg && *msg ? msg : "libexodusii failed"));
  };
  int cpu_word = 8, io_word = 8;
  exo = ex_create(tmp.c_str(), EX_NOCLOBBER | EX_LARGE_MODEL, &cpu_word, &io_word);
  if (exo < 0) {
    exo = -1;
    return ex_fail("create");
  }
  if (ex_put_init(exo, "dualblock hex mesh", 3, static_cast<int64_t>(np), static_cast<int64_t>(nh),
                  static_cast<int64_t>(nb), static_cast<int64_t>(node_sets.size()),
                  static_cast<int64_t>(side_sets.size())) < 0)
    return ex_fail("init");
  {
    std::array<std::vector<double>, 3> xyz;
    for (int k = 0; k < 3; ++k) {
      xyz[k].resize(np);
      for (std::size_t p = 0; p < np; ++p) xyz[k][p] = mesh.points[p][k];
    }
    if (np > 0 && ex_put_coord(exo, xyz[0].data(), xyz[1].data(), xyz[2].data()) < 0) return ex_fail("coordinates");
    NameArray axes({"x", "y", "z"});
    if (ex_put_coord_names(exo, axes.data()) < 0) return ex_fail("coordinate names");
  }
  std::vector<int> connectivity;
  std::vector<std::string> block_names;
  for (std::size_t b = 0; b < nb; ++b) {
    const int id = static_cast<int>(b + 1);
    const auto& hexes = block_hexes[b];
    if (ex_put_block(exo, EX_ELEM_BLOCK, id, "HEX8", static_cast<int64_t>(hexes.size()), 8, 0, 0, 0) < 0)
      return ex_fail("element block");
    connectivity.clear();
    for (std::uint32_t h : hexes)
      for (std::uint32_t v : mesh.hexes[h]) connectivity.push_back(static_cast<int>(v + 1));
    if (!hexes.empty() && ex_put_conn(exo, EX_ELEM_BLOCK, id, connectivity.data(), nullptr, nullptr) < 0)
      return ex_fail("connectivity");
    block_names.push_back(fmt::format("block_{}", b));
  }
  if (nb > 0) {
    NameArray names(block_names);
    if (ex_put_names(exo, EX_ELEM_BLOCK, names.data()) < 0) return ex_fail("block names");
  }
  if (nh > 0 && ex_put_id_map(exo, EX_ELEM_MAP, element_map.data()) < 0) return ex_fail("element map");
  std::vector<std::string> names;
  for (std::size_t k = 0; k < side_sets.size(); ++k) {
    const SideSet& set = side_sets[k];
    if (ex_put_set_param(exo, EX_SIDE_SET, side_set_ids[k], static_cast<int64_t>(set.elements.size()), 0) < 0 ||
        ex_put_set(exo, EX_SIDE_SET, side_set_ids[k], set.elements.data(), set.sides.data()) < 0)
      return ex_fail("side set");
    names.push_back(set.name);
  }
  if (!side_sets.empty()) {
    NameArray array(names);
    if (ex_put_names(exo, EX_SIDE_SET, array.data()) < 0) return ex_fail("side set names");
  }
  names.clear();
  for (std::size_t k = 0; k < node_sets.size(); ++k) {
    const NodeSet& set = node_sets[k];
    if (ex_put_set_param(exo, EX_NODE_SET, node_set_ids[k], static_cast<int64_t>(set.nodes.size()), 0) < 0 ||
        ex_put_set(exo, EX_NODE_SET, node_set_ids[k], set.nodes.data(), nullptr) < 0)
      return ex_fail("node set");
    names.push_back(set.name);
  }
  if (!node_sets.empty()) {
    NameArray array(names);
    if (ex_put_names(exo, EX_NODE_SET, array.data()) < 0) return ex_fail("node set names");
  }
  if (scaled_jacobian && nb > 0) {
    NameArray variable({"scaled_jacobian"});
    const double time = 0;
    if (ex_put_variable_param(exo, EX_ELEM_BLOCK, 1) < 0 || ex_put_variable_names(exo, EX_ELEM_BLOCK, 1, variable.data()) < 0 ||
        ex_put_time(exo, 1, &time) < 0)
      return ex_fail("element variable");
    std::vector<double> values;
    for (std::size_t b = 0; b < nb; ++b) {
      values.clear();
      for (std::uint32_t h : block_hexes[b]) values.push_back((*scaled_jacobian)[h]);
      if (!values.empty() &&
          ex_put_var(exo, 1, EX_ELEM_BLOCK, 1, static_cast<int>(b + 1), static_cast<int64_t>(values.size()), values.data()) < 0)
        return ex_fail("scaled_jacobian values");
    }
  }
  const int closed = ex_close(exo);
  exo = -1;
  if (closed < 0) return ex_fail("close");
  return sync_and_rename(tmp, path);
}

}  // namespace dualblock
