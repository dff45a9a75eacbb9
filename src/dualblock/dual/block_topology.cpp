#include "dualblock/dual/block_topology.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <variant>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace dualblock {

namespace {

constexpr std::array<int, 8> kOctantCorner = {0, 1, 3, 2, 4, 5, 7, 6};  // VTK corner of octant i + 2j + 4k
constexpr std::array<std::array<int, 4>, 6> kHexFaces = {
    {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};

std::string point_text(const Vec3& p) { return fmt::format("({:.4g}, {:.4g}, {:.4g})", p[0], p[1], p[2]); }

std::string octant_text(int octant) {
  return fmt::format("{}{}{}", octant & 1 ? '+' : '-', octant & 2 ? '+' : '-', octant & 4 ? '+' : '-');
}

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::min(1.0, std::abs(dot(a, b)))) * 180.0 / std::numbers::pi;
}

// The sheet piece in tet t: its normal and a point on it (mean of its cuts on t's edges).
bool piece_plane(const TetMesh& mesh, const DualSheet& sheet, TetId t, std::uint32_t piece, Vec3& point, Vec3& normal) {
  auto it = std::lower_bound(sheet.pieces.begin(), sheet.pieces.end(), std::make_pair(t.value, piece),
                             [](const SheetTetPiece& p, const std::pair<std::uint32_t, std::uint32_t>& key) {
                               return std::make_pair(p.tet.value, p.piece) < key;
                             });
  if (it == sheet.pieces.end() || it->tet != t || it->piece != piece) return false;
  normal = it->normal;
  Vec3 sum{0, 0, 0};
  int n = 0;
  for (int e = 0; e < 6; ++e) {
    const EdgeId edge = mesh.tet_edge(t, e);
    auto c = std::lower_bound(sheet.cuts.begin(), sheet.cuts.end(), std::make_pair(edge.value, piece),
                              [](const EdgeCut& cut, const std::pair<std::uint32_t, std::uint32_t>& key) {
                                return std::make_pair(cut.edge.value, cut.piece) < key;
                              });
    if (c != sheet.cuts.end() && c->edge == edge && c->piece == piece) {
      sum = sum + c->point;
      ++n;
    }
  }
  point = n > 0 ? (1.0 / n) * sum : mesh.tet_centroid(t);
  return true;
}

// The side of `sheet` that `zone` lies on near `at`: the two ends of a cut edge lie on the two sides
// of the sheet, so each cut with an end in the zone tells the zone's side along the edge; the
// kSideVotes cuts nearest `at` vote, each by its edge's component along `normal` (the sheet's normal
// at the dual node), so that an edge running almost along the sheet counts little. 0 when the sheet
// cuts no edge of the zone. Cost: O(cuts of the sheet).
constexpr std::size_t kSideVotes = 6;

double zone_side(const TetMesh& mesh, const DualSheet& sheet, const DualStructure& dual, std::uint32_t zone,
                 const Vec3& at, const Vec3& normal) {
  std::vector<std::pair<double, double>> votes;  // (distance to at, signed length along normal)
  for (const EdgeCut& c : sheet.cuts) {
    const auto ends = mesh.edge_vertices(c.edge);
    for (int e = 0; e < 2; ++e)
      if (dual.vertex_zone[ends[e].index()] == ZoneId(zone))
        votes.emplace_back(norm(c.point - at), dot(mesh.point(ends[e]) - mesh.point(ends[1 - e]), normal));
  }
  const std::size_t k = std::min(kSideVotes, votes.size());
  std::partial_sort(votes.begin(), votes.begin() + static_cast<std::ptrdiff_t>(k), votes.end());
  double sum = 0;
  for (std::size_t i = 0; i < k; ++i) sum += votes[i].second;
  return sum > 0 ? 1.0 : sum < 0 ? -1.0 : 0.0;
}

double mean_edge(const TetMesh& mesh, const std::vector<TetId>& tets) {
  double sum = 0;
  int n = 0;
  for (TetId t : tets)
    for (int e = 0; e < 6; ++e) {
      const auto ends = mesh.edge_vertices(mesh.tet_edge(t, e));
      sum += norm(mesh.point(ends[1]) - mesh.point(ends[0]));
      ++n;
    }
  return n > 0 ? sum / n : 0;
}

struct NodeFrame {
  std::array<Vec3, 3> point{}, normal{};
  double edge = 0;     // mean edge length of the node's tets
  double radius = 0;   // largest distance of a node tet's centroid from the node's centre
  double crossing_angle_deg = 90;
  std::array<std::uint32_t, 3> sheets{};
};

std::optional<NodeFrame> node_frame(const TetMesh& mesh, const std::map<std::uint32_t, const DualSheet*>& by_id,
                                    const DualNode& node) {
  NodeFrame f;
  for (int k = 0; k < 3; ++k) {
    f.sheets[k] = node.label[k].sheet;
    const DualSheet* sheet = by_id.at(node.label[k].sheet);
    bool found = false;
    for (TetId t : node.tets)
      if (piece_plane(mesh, *sheet, t, node.label[k].piece, f.point[k], f.normal[k])) {
        found = true;
        break;
      }
    if (!found) return std::nullopt;
    // The normal: the mean of the sheet's piece normals near the node, weighted by the area of their
    // cut polygons (a piece through a vertex of its tet has a tiny polygon and a meaningless normal).
    const double reach = 2 * mean_edge(mesh, node.tets) + [&] {
      double r = 0;
      for (TetId t : node.tets) r = std::max(r, norm(mesh.tet_centroid(t) - node.centre));
      return r;
    }();
    Vec3 sum{0, 0, 0};
    for (const SheetTetPiece& piece : sheet->pieces) {
      if (piece.num_cuts < 3 || norm(mesh.tet_centroid(piece.tet) - node.centre) > reach) continue;
      std::array<Vec3, 4> q{};
      for (std::uint8_t c = 0; c < piece.num_cuts && c < 4; ++c) q[c] = sheet->cuts[piece.cuts[c]].point;
      // The largest triangle on its cuts (a quad's cuts come in any order).
      double area = 0.5 * norm(cross(q[1] - q[0], q[2] - q[0]));
      if (piece.num_cuts == 4)
        for (const auto& [i, j, l] : {std::array<int, 3>{0, 1, 3}, {0, 2, 3}, {1, 2, 3}})
          area = std::max(area, 0.5 * norm(cross(q[j] - q[i], q[l] - q[i])));
      const Vec3 reference = norm(sum) > 0 ? sum : f.normal[k];
      sum = sum + area * (dot(piece.normal, reference) >= 0 ? piece.normal : -1.0 * piece.normal);
    }
    if (norm(sum) > 1e-9) f.normal[k] = (1.0 / norm(sum)) * sum;
  }
  for (TetId t : node.tets) f.radius = std::max(f.radius, norm(mesh.tet_centroid(t) - node.centre));
  f.edge = mean_edge(mesh, node.tets);
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) f.crossing_angle_deg = std::min(f.crossing_angle_deg, angle_deg(f.normal[i], f.normal[j]));
  return f;
}

std::string node_text(std::uint32_t n, const DualNode& node) {
  return fmt::format("dual node {} (sheets {}, {} and {} at {})", n, node.label[0].sheet, node.label[1].sheet,
                     node.label[2].sheet, point_text(node.centre));
}

Violation node_violation(std::uint32_t n, const DualNode& node, std::string message, std::vector<std::uint32_t> zones = {}) {
  Violation v;
  v.rule = 9;
  v.message = node_text(n, node) + ": " + std::move(message);
  v.zones = std::move(zones);
  v.entities = {{"dual_node", n}};
  for (const auto& m : node.label) v.entities.push_back({"sheet", m.sheet});
  v.at = node.centre;
  return v;
}

// Why an octant is missing or doubled: the pair of sheets closest to parallel, and any stop.
std::string octant_advice(const NodeFrame& f, const std::vector<SheetRef>& sheets) {
  std::string why;
  double closest = 90;
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) {
      const double a = angle_deg(f.normal[i], f.normal[j]);
      if (a < 25 && a < closest) {
        closest = a;
        why = fmt::format("sheets {} and {} meet at {:.0f} deg there and run side by side rather than cross; move one "
                          "of them or remove it",
                          f.sheets[i], f.sheets[j], a);
      }
    }
  for (const SheetRef& s : sheets)
    if (std::find(f.sheets.begin(), f.sheets.end(), s.id) != f.sheets.end())
      for (const SheetStop& stop : s.sheet->stops)
        if (stop.reason != SheetStop::Reason::boundary_layer_end && why.empty())
          why = fmt::format("sheet {} stops at {} ({}); remove it or pick it elsewhere", s.id, point_text(stop.at),
                            stop.message);
  if (why.empty())
    why = "another sheet or the boundary passes through the crossing, leaving no mesh vertex in that octant; move one of "
          "the sheets or load a finer mesh";
  return why;
}

struct Candidate {
  double distance;
  std::uint32_t zone;
  Vec3 nearest;
};

// The zones bounded by all three sheets of the node, nearest first.
std::vector<Candidate> candidate_zones(const TetMesh& mesh, const DualStructure& dual, const DualNode& node) {
  std::vector<Candidate> out;
  for (std::uint32_t z = 0; z < dual.zones.size(); ++z) {
    const DualZone& zone = dual.zones[z];
    bool has_all = true;
    for (const auto& m : node.label)
      has_all = has_all && std::binary_search(zone.bounding_sheets.begin(), zone.bounding_sheets.end(), m.sheet);
    if (!has_all) continue;
    Candidate c{std::numeric_limits<double>::infinity(), z, {}};
    for (VertexId v : zone.vertices) {  // zones one tet thick have vertices but no uncut tet
      const double d = norm(mesh.point(v) - node.centre);
      if (d < c.distance) c.distance = d, c.nearest = mesh.point(v);
    }
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(),
            [](const Candidate& a, const Candidate& b) { return std::tie(a.distance, a.zone) < std::tie(b.distance, b.zone); });
  return out;
}

int octant_of(const TetMesh& mesh, const std::map<std::uint32_t, const DualSheet*>& by_id, const DualStructure& dual,
              const DualNode& node, const NodeFrame& f, const Candidate& c) {
  const double handedness = dot(cross(f.normal[0], f.normal[1]), f.normal[2]);
  int octant = 0;
  for (int k = 0; k < 3; ++k) {
    double side = zone_side(mesh, *by_id.at(f.sheets[k]), dual, c.zone, node.centre, f.normal[k]);
    if (side == 0) side = dot(c.nearest - f.point[k], f.normal[k]);
    if (k == 2 && handedness < 0) side = -side;  // right-handed axes
    if (side > 0) octant |= 1 << k;
  }
  return octant;
}

// The block of one dual node, or the violation that prevents it.
std::variant<TopologyBlock, Violation> node_block(const TetMesh& mesh, const std::vector<SheetRef>& sheets,
                                                  const std::map<std::uint32_t, const DualSheet*>& by_id,
                                                  const DualStructure& dual, std::uint32_t n,
                                                  const BlockTopologyOptions& options) {
  const DualNode& node = dual.nodes[n];
  const auto frame = node_frame(mesh, by_id, node);
  if (!frame) return node_violation(n, node, "a sheet of its label does not cross its tets");
  const NodeFrame& f = *frame;
  if (f.crossing_angle_deg < options.min_crossing_angle_deg) {
    std::string pair;
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        if (pair.empty() && angle_deg(f.normal[i], f.normal[j]) <= f.crossing_angle_deg + 1e-9)
          pair = fmt::format("sheets {} and {}", f.sheets[i], f.sheets[j]);
    if (f.crossing_angle_deg < 2)
      return node_violation(n, node,
                            fmt::format("{} run parallel ({:.1f} deg) about an edge apart and do not cross: move them "
                                        "apart (or load a finer mesh), or remove one",
                                        pair, f.crossing_angle_deg));
    return node_violation(n, node,
                          fmt::format("{} cross at {:.1f} deg (less than {:.0f}): the block there would be flat; move one "
                                      "of them so that they cross more steeply, or remove one",
                                      pair, f.crossing_angle_deg, options.min_crossing_angle_deg));
  }
  std::vector<Candidate> candidates = candidate_zones(mesh, dual, node);
  const double reach = f.radius + options.max_corner_distance_edges * f.edge;
  std::vector<Candidate> near;
  for (const Candidate& c : candidates)
    if (c.distance <= reach && near.size() < 8) near.push_back(c);
  TopologyBlock block;
  block.dual_node = n;
  block.crossing_angle_deg = f.crossing_angle_deg;
  std::array<std::uint32_t, 8> filled;
  filled.fill(kInvalidIndex);
  for (const Candidate& c : near) {
    const int octant = octant_of(mesh, by_id, dual, node, f, c);
    const int corner = kOctantCorner[octant];
    if (filled[corner] != kInvalidIndex)
      return node_violation(n, node,
                            fmt::format("zones {} and {} lie on the same side of all three sheets ({}); {}", filled[corner],
                                        c.zone, octant_text(octant), octant_advice(f, sheets)),
                            {filled[corner], c.zone});
    filled[corner] = c.zone;
  }
  if (near.size() < 8) {
    std::vector<std::string> empty;
    for (int octant = 0; octant < 8; ++octant)
      if (filled[kOctantCorner[octant]] == kInvalidIndex) empty.push_back(octant_text(octant));
    std::string far;
    if (candidates.size() > near.size())
      far = fmt::format(" (the nearest other zone bounded by the three sheets, {}, is {:.3g} away, beyond {:.3g})",
                        candidates[near.size()].zone, candidates[near.size()].distance, reach);
    std::vector<std::uint32_t> zones;
    for (const Candidate& c : near) zones.push_back(c.zone);
    return node_violation(n, node,
                          fmt::format("only {} zones lie around it, a block needs 8; octant{} {} hold{} no zone{}; {}",
                                      near.size(), empty.size() > 1 ? "s" : "", fmt::join(empty, ", "),
                                      empty.size() > 1 ? "" : "s", far, octant_advice(f, sheets)),
                          zones);
  }
  block.zones = filled;
  return block;
}

std::array<std::uint32_t, 8> sorted_zones(const TopologyBlock& b) {
  auto z = b.zones;
  std::sort(z.begin(), z.end());
  return z;
}

Vec3 zones_point(const DualStructure& dual, const std::vector<std::uint32_t>& zones) {
  Vec3 sum{0, 0, 0};
  for (std::uint32_t z : zones) sum = sum + dual.zones[z].inside;
  return zones.empty() ? sum : (1.0 / static_cast<double>(zones.size())) * sum;
}

// The closest two tets of two nodes, centroid to centroid. Cost: O(|a| |b|), both small.
double node_gap(const TetMesh& mesh, const DualNode& a, const DualNode& b) {
  double best = std::numeric_limits<double>::infinity();
  for (TetId s : a.tets)
    for (TetId t : b.tets) best = std::min(best, norm(mesh.tet_centroid(s) - mesh.tet_centroid(t)));
  return best;
}

// A crossing of three sheets split into several tet clusters: nodes of the same sheets, on the same
// 8 zones in the same octants, within this many edge lengths of each other (oblique crossings break
// the band of triple tets apart). Farther apart they are two crossings that no sheet separates.
constexpr double kSplitCrossingEdges = 4.0;

// Nodes of the same three sheets on the same 8 zones: one block when they are one crossing, a
// violation when they are two.
void merge_crossings(const TetMesh& mesh, const DualStructure& dual, std::vector<TopologyBlock>& blocks,
                     std::vector<Violation>& problems) {
  std::map<std::pair<std::array<std::uint32_t, 3>, std::array<std::uint32_t, 8>>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const auto& label = dual.nodes[blocks[i].dual_node].label;
    groups[{{label[0].sheet, label[1].sheet, label[2].sheet}, sorted_zones(blocks[i])}].push_back(i);
  }
  std::vector<char> drop(blocks.size(), 0);
  for (auto& [key, members] : groups) {
    if (members.size() < 2) continue;
    // The largest cluster stands for the crossing.
    std::size_t keep = members.front();
    for (std::size_t m : members)
      if (dual.nodes[blocks[m].dual_node].tets.size() > dual.nodes[blocks[keep].dual_node].tets.size()) keep = m;
    const DualNode& a = dual.nodes[blocks[keep].dual_node];
    for (std::size_t m : members) {
      if (m == keep) continue;
      drop[m] = 1;
      const DualNode& b = dual.nodes[blocks[m].dual_node];
      const double edge = 0.5 * (mean_edge(mesh, a.tets) + mean_edge(mesh, b.tets));
      if (blocks[m].zones == blocks[keep].zones && node_gap(mesh, a, b) <= kSplitCrossingEdges * edge) {
        blocks[keep].merged_nodes.push_back(blocks[m].dual_node);
        continue;
      }
      Violation v;
      v.rule = 10;
      v.message = fmt::format(
          "dual nodes {} and {} (sheets {}, {} and {} crossing twice, {:.3g} apart at {} and {}) lie between the same 8 "
          "zones: no sheet separates the two crossings, so both would be one block; add a sheet between them, or move "
          "one of the three so that they cross once",
          blocks[keep].dual_node, blocks[m].dual_node, key.first[0], key.first[1], key.first[2], norm(a.centre - b.centre),
          point_text(a.centre), point_text(b.centre));
      v.zones.assign(key.second.begin(), key.second.end());
      v.entities = {{"dual_node", blocks[keep].dual_node}, {"dual_node", blocks[m].dual_node}};
      for (std::uint32_t s : key.first) v.entities.push_back({"sheet", s});
      v.at = b.centre;
      problems.push_back(std::move(v));
    }
    std::sort(blocks[keep].merged_nodes.begin(), blocks[keep].merged_nodes.end());
  }
  std::vector<TopologyBlock> kept;
  for (std::size_t i = 0; i < blocks.size(); ++i)
    if (!drop[i]) kept.push_back(std::move(blocks[i]));
  blocks = std::move(kept);
}

// Two blocks on one set of zones, or a face (4 zones) of more than two blocks.
void check_faces(const DualStructure& dual, const std::vector<TopologyBlock>& blocks, std::vector<Violation>& problems) {
  std::map<std::array<std::uint32_t, 8>, std::size_t> by_zones;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    auto [it, inserted] = by_zones.try_emplace(sorted_zones(blocks[i]), i);
    if (inserted) continue;
    const TopologyBlock& a = blocks[it->second];
    Violation v;
    v.rule = 10;
    v.message = fmt::format("dual nodes {} and {} (at {} and {}) give blocks on the same 8 zones: two crossings of "
                            "different sheets meet the same zones; remove or move one of their sheets",
                            a.dual_node, blocks[i].dual_node, point_text(dual.nodes[a.dual_node].centre),
                            point_text(dual.nodes[blocks[i].dual_node].centre));
    v.zones.assign(it->first.begin(), it->first.end());
    v.entities = {{"dual_node", a.dual_node}, {"dual_node", blocks[i].dual_node}};
    v.at = dual.nodes[blocks[i].dual_node].centre;
    problems.push_back(std::move(v));
  }
  std::map<std::array<std::uint32_t, 4>, std::vector<std::size_t>> faces;
  for (std::size_t i = 0; i < blocks.size(); ++i)
    for (const auto& f : kHexFaces) {
      std::array<std::uint32_t, 4> key{blocks[i].zones[f[0]], blocks[i].zones[f[1]], blocks[i].zones[f[2]],
                                       blocks[i].zones[f[3]]};
      std::sort(key.begin(), key.end());
      faces[key].push_back(i);
    }
  for (const auto& [key, owners] : faces) {
    if (owners.size() <= 2) continue;
    // Repeated blocks are reported above.
    std::vector<std::uint32_t> nodes;
    for (std::size_t b : owners) nodes.push_back(blocks[b].dual_node);
    Violation v;
    v.rule = 10;
    v.zones.assign(key.begin(), key.end());
    v.at = zones_point(dual, v.zones);
    v.message = fmt::format("the block face on zones {}, {}, {} and {} at {} is shared by {} blocks (dual nodes {}): a "
                            "face bounds at most two; the sheets around it cross more often than the zones allow (two "
                            "crossings of the same sheets close together); move or remove one of the sheets",
                            key[0], key[1], key[2], key[3], point_text(v.at), owners.size(), fmt::join(nodes, ", "));
    for (std::uint32_t n : nodes) v.entities.push_back({"dual_node", n});
    problems.push_back(std::move(v));
  }
}

}  // namespace

BlockTopology assemble_block_topology(const TetMesh& mesh, const std::vector<SheetRef>& sheets, const DualStructure& dual,
                                      const BlockTopologyOptions& options) {
  BlockTopology out;
  std::map<std::uint32_t, const DualSheet*> by_id;
  for (const SheetRef& s : sheets) by_id[s.id] = s.sheet;
  std::vector<TopologyBlock> blocks;
  for (std::uint32_t n = 0; n < dual.nodes.size(); ++n) {
    auto result = node_block(mesh, sheets, by_id, dual, n, options);
    if (auto* v = std::get_if<Violation>(&result))
      out.problems.push_back(std::move(*v));
    else
      blocks.push_back(std::move(std::get<TopologyBlock>(result)));
  }
  merge_crossings(mesh, dual, blocks, out.problems);
  check_faces(dual, blocks, out.problems);
  out.blocks = std::move(blocks);
  out.node_block.assign(dual.nodes.size(), BlockId::invalid());
  for (std::uint32_t b = 0; b < out.blocks.size(); ++b) {
    out.node_block[out.blocks[b].dual_node] = BlockId(b);
    for (std::uint32_t m : out.blocks[b].merged_nodes) out.node_block[m] = BlockId(b);
  }

  // Coverage: every zone is the corner of a block, or that region of the part is left unmeshed.
  std::vector<char> used(dual.zones.size(), 0);
  for (const TopologyBlock& b : out.blocks)
    for (std::uint32_t z : b.zones) used[z] = 1;
  // A node that failed above may have been meant to use a zone: only zones no node reaches are
  // reported here, so that each problem is told once.
  std::vector<char> reached = used;
  for (const Violation& v : out.problems)
    for (std::uint32_t z : v.zones) reached[z] = 1;
  for (std::uint32_t z = 0; z < dual.zones.size(); ++z) {
    if (used[z]) continue;
    out.uncovered_zones.push_back(z);
    if (reached[z] || dual.nodes.empty()) continue;
    const DualZone& zone = dual.zones[z];
    Violation v;
    v.rule = 11;
    v.zones = {z};
    v.at = zone.inside;
    for (std::uint32_t s : zone.bounding_sheets) v.entities.push_back({"sheet", s});
    v.message = fmt::format("zone {} ({} tets, {} vertices, at {}) is a corner of no block: no three of its sheets "
                            "({}) cross next to it, so this region of the part would be left out of the mesh; add a "
                            "sheet that crosses its sheets inside it, or remove the sheet that cuts it off",
                            z, zone.tets.size(), zone.vertices.size(), point_text(zone.inside),
                            zone.bounding_sheets.empty() ? std::string("none") : fmt::format("{}", fmt::join(zone.bounding_sheets, ", ")));
    out.problems.push_back(std::move(v));
  }
  std::stable_sort(out.problems.begin(), out.problems.end(),
                   [](const Violation& a, const Violation& b) { return a.rule < b.rule; });
  return out;
}

}  // namespace dualblock
