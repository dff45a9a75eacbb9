#include "dualblock/blocks/block_structure.h"

#include <algorithm>
#include <numbers>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include <fmt/format.h>

namespace dualblock {

namespace {

constexpr std::array<std::array<int, 3>, 8> kHexCornerNeighbours = {
    {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7}, {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}}};
constexpr std::array<std::array<int, 4>, 6> kHexFaces = {
    {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};
constexpr std::array<std::array<int, 2>, 12> kHexEdges = {
    {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};
// VTK corner index of octant (i, j, k).
constexpr std::array<int, 8> kOctantCorner = {0, 1, 3, 2, 4, 5, 7, 6};  // index i + 2j + 4k

std::string point_text(const Vec3& p) { return fmt::format("({:.4g}, {:.4g}, {:.4g})", p[0], p[1], p[2]); }

// The surfaces and curves a classified point lies on.
// An edge's curve may be at most this many times its chord: a semicircle is 1.57, three quarters of a
// circle 3.33 (a block edge over more of a circle than that is the curve's other side).
constexpr double kLongWayRound = 3.0;

void entities_of(const GeometryModel& geometry, const Classification& c, std::vector<std::uint32_t>& surfaces,
                 std::vector<std::uint32_t>& curves) {
  surfaces.clear();
  curves.clear();
  if (c.dim == 0) {
    for (CurveId curve : geometry.vertices[c.id].curves) {
      curves.push_back(curve.value);
      for (SurfaceId s : geometry.curves[curve.index()].surfaces) surfaces.push_back(s.value);
    }
  } else if (c.dim == 1) {
    curves.push_back(c.id);
    for (SurfaceId s : geometry.curves[c.id].surfaces) surfaces.push_back(s.value);
  } else if (c.dim == 2) {
    surfaces.push_back(c.id);
  }
  std::sort(surfaces.begin(), surfaces.end());
  surfaces.erase(std::unique(surfaces.begin(), surfaces.end()), surfaces.end());
  std::sort(curves.begin(), curves.end());
  curves.erase(std::unique(curves.begin(), curves.end()), curves.end());
}

std::vector<std::uint32_t> intersect(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  std::vector<std::uint32_t> out;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

// The surfaces of a boundary face whose nodes share no surface, when each node lies on a surface of
// one group of surfaces joined by smooth curves (tangent surfaces: a tube and the plane tangent to
// it, a round top and the flat faces it continues): the face lies across the tangent join. The
// group's surfaces that its nodes lie on, sorted; empty when there is no such group (the face then
// leaves a gap).
// When the group's surfaces are joined only through other surfaces of the component (a fillet split
// in two patches, the face's nodes on the outer ones), those are added, provided the surface turns
// by at most kMaxTurnDeg from the mean of the normals at its nodes: two planes tangent to opposite
// sides of a tube are joined through the tube, and a face from one to the other folds.
constexpr double kMaxTurnDeg = 80.0;

std::vector<std::uint32_t> smooth_group(const GeometryModel& geometry, const std::vector<PrimalNode>& nodes,
                                        const std::array<std::uint32_t, 4>& face_nodes,
                                        const std::function<Vec3(std::uint32_t node)>& normal_at) {
  // Smooth components of the surfaces (union-find).
  std::vector<std::uint32_t> parent(geometry.surfaces.size());
  for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const GeomCurve& curve : geometry.curves)
    if (curve.kind == CurveKind::smooth)
      for (std::size_t k = 1; k < curve.surfaces.size(); ++k) {
        const std::uint32_t a = find(curve.surfaces[0].value), b = find(curve.surfaces[k].value);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
  std::array<std::vector<std::uint32_t>, 4> node_surfaces;
  std::vector<std::uint32_t> c;
  for (int k = 0; k < 4; ++k) {
    entities_of(geometry, nodes[face_nodes[k]].on, node_surfaces[k], c);
    if (node_surfaces[k].empty()) return {};  // an interior node
  }
  std::vector<std::uint32_t> best;
  for (std::uint32_t root : node_surfaces[0]) {
    root = find(root);
    std::vector<std::uint32_t> group;
    bool all = true;
    for (const auto& surfaces : node_surfaces) {
      bool hit = false;
      for (std::uint32_t s : surfaces)
        if (find(s) == root) hit = true, group.push_back(s);
      all = all && hit;
    }
    if (!all) continue;
    std::sort(group.begin(), group.end());
    group.erase(std::unique(group.begin(), group.end()), group.end());
    if (group.size() < 2 || (!best.empty() && group.size() >= best.size())) continue;
    // Joined to one another directly: two planes tangent to the two sides of a tube are not.
    std::vector<std::uint32_t> reached{group.front()};
    for (bool grew = true; grew;) {
      grew = false;
      for (const GeomCurve& curve : geometry.curves) {
        if (curve.kind != CurveKind::smooth) continue;
        for (SurfaceId a : curve.surfaces)
          for (SurfaceId b : curve.surfaces) {
            const bool in_a = std::find(reached.begin(), reached.end(), a.value) != reached.end();
            const bool in_b = std::find(reached.begin(), reached.end(), b.value) != reached.end();
            if (in_a && !in_b && std::binary_search(group.begin(), group.end(), b.value)) {
              reached.push_back(b.value);
              grew = true;
            }
          }
      }
    }
    if (reached.size() == group.size()) {
      best = group;
      continue;
    }
    // Through the rest of the component: breadth-first over smooth curves from the first surface,
    // then the surfaces on the paths to the others.
    std::map<std::uint32_t, std::uint32_t> from{{group.front(), group.front()}};
    std::vector<std::uint32_t> queue{group.front()};
    for (std::size_t head = 0; head < queue.size(); ++head)
      for (const GeomCurve& curve : geometry.curves) {
        if (curve.kind != CurveKind::smooth) continue;
        const bool touches = std::any_of(curve.surfaces.begin(), curve.surfaces.end(),
                                         [&](SurfaceId x) { return x.value == queue[head]; });
        if (!touches) continue;
        for (SurfaceId b : curve.surfaces)
          if (from.emplace(b.value, queue[head]).second) queue.push_back(b.value);
      }
    std::vector<std::uint32_t> extended = group;
    bool joined = true;
    for (std::uint32_t member : group) {
      if (!from.count(member)) {
        joined = false;
        break;
      }
      for (std::uint32_t x = member; x != group.front(); x = from.at(x)) extended.push_back(x);
    }
    if (!joined || !normal_at) continue;
    // The boundary under the face must not fold: every node's normal within kMaxTurnDeg of their mean
    // (a side of a rounded cube: 55 deg at its four rounded corners, more on a coarse mesh; a half
    // tube: 90).
    std::array<Vec3, 4> normals;
    Vec3 mean{0, 0, 0};
    for (int i = 0; i < 4; ++i) mean = mean + (normals[i] = normal_at(face_nodes[i]));
    if (norm(mean) < 1e-9) continue;
    mean = (1.0 / norm(mean)) * mean;
    const double min_dot = std::cos(kMaxTurnDeg * std::acos(-1.0) / 180.0);
    if (std::any_of(normals.begin(), normals.end(), [&](const Vec3& n) { return dot(n, mean) < min_dot; })) continue;
    std::sort(extended.begin(), extended.end());
    extended.erase(std::unique(extended.begin(), extended.end()), extended.end());
    if (best.empty() || extended.size() < best.size()) best = extended;
  }
  return best;
}

// Two sharp curves, one under each end of a block edge, that continue each other through a vertex
// that is not a corner (a round top's arc and the straight edge it is tangent to): the edge runs
// along both. {0, 0} when there are none.
std::array<std::uint32_t, 2> curve_chain(const GeometryModel& geometry, const std::vector<std::uint32_t>& a,
                                         const std::vector<std::uint32_t>& b) {
  for (std::uint32_t ca : a)
    for (std::uint32_t cb : b) {
      if (ca == cb) continue;
      const GeomCurve& x = geometry.curves[ca];
      const GeomCurve& y = geometry.curves[cb];
      if (x.kind != CurveKind::sharp || y.kind != CurveKind::sharp) continue;
      for (GeomVertexId v : x.vertices)
        if (!geometry.vertices[v.index()].corner && std::find(y.vertices.begin(), y.vertices.end(), v) != y.vertices.end())
          return {ca, cb};
    }
  return {0, 0};
}

// Each zone's part of the boundary: the boundary faces with a vertex in the zone, their area-weighted
// centroid and mean outer normal (each face weighted by the share of its vertices in the zone).
struct BoundaryPatch {
  std::vector<BoundaryFaceId> faces;
  Vec3 centre{};
  Vec3 normal{};  // unit, or 0
  double weight = 0;
  bool curved = false;  // its normals spread by more than kFlatPatch allows
};

// A patch whose mean normal keeps this share of its area is flat (one plane, within about 10 deg).
constexpr double kFlatPatch = 0.985;

std::vector<BoundaryPatch> boundary_patches(const TetMesh& mesh, const DualStructure& dual) {
  std::vector<BoundaryPatch> out(dual.zones.size());
  for (std::uint32_t f = 0; f < mesh.num_boundary_faces(); ++f) {
    const auto v = mesh.boundary_face_vertices(BoundaryFaceId(f));
    const Vec3 c = (1.0 / 3.0) * (mesh.point(v[0]) + mesh.point(v[1]) + mesh.point(v[2]));
    const double area = mesh.boundary_face_area(BoundaryFaceId(f));
    Vec3 n = mesh.boundary_face_normal(BoundaryFaceId(f));
    if (norm(n) > 0) n = (1.0 / norm(n)) * n;
    for (int k = 0; k < 3; ++k) {
      const ZoneId z = dual.vertex_zone[v[k].index()];
      if (!z.valid()) continue;
      BoundaryPatch& p = out[z.index()];
      if (p.faces.empty() || p.faces.back() != BoundaryFaceId(f)) p.faces.push_back(BoundaryFaceId(f));
      p.centre = p.centre + (area / 3.0) * c;
      p.normal = p.normal + (area / 3.0) * n;
      p.weight += area / 3.0;
    }
  }
  for (BoundaryPatch& p : out) {
    if (p.weight > 0) p.centre = (1.0 / p.weight) * p.centre;
    p.curved = p.weight > 0 && norm(p.normal) < kFlatPatch * p.weight;
    if (norm(p.normal) > 1e-12) p.normal = (1.0 / norm(p.normal)) * p.normal;
  }
  return out;
}

// Where the line through the patch's centroid along its mean normal meets the patch (the hit nearest
// the centroid): the middle of the zone's boundary as seen from the part, e.g. the round of a rounded
// corner for a zone spanning three faces there, the centroid itself on a flat face. Returns the face.
BoundaryFaceId patch_middle(const TetMesh& mesh, const BoundaryPatch& patch, Vec3& hit) {
  BoundaryFaceId best_face;
  double best = std::numeric_limits<double>::infinity();
  const Vec3& o = patch.centre;
  const Vec3& d = patch.normal;
  for (BoundaryFaceId f : patch.faces) {
    const auto v = mesh.boundary_face_vertices(f);
    const Vec3 a = mesh.point(v[0]), e1 = mesh.point(v[1]) - a, e2 = mesh.point(v[2]) - a;
    const Vec3 p = cross(d, e2);
    const double det = dot(e1, p);
    if (std::abs(det) < 1e-14 * norm(e1) * norm(e2)) continue;
    const Vec3 s = o - a;
    const double u = dot(s, p) / det;
    const Vec3 q = cross(s, e1);
    const double w = dot(d, q) / det;
    const double tol = 1e-9;
    if (u < -tol || w < -tol || u + w > 1 + tol) continue;
    const double t = dot(e2, q) / det;
    if (std::abs(t) < best) {
      best = std::abs(t);
      best_face = f;
      hit = o + t * d;
    }
  }
  return best_face;
}

// On its corner; else projected on the nearest sharp curve it touches; else on the surface it
// touches: where the zone's part of the boundary is curved, at its middle (patch_middle: a zone at a
// rounded corner of a part with no sharp curve goes on the round, not on the flat face nearest its
// volume centre), else nearest the zone's centre; else at its centre. A vertex that is not a corner (a circle's seam end) and a smooth or seam curve are not
// features: a node is not pinned to them.
PrimalNode place_node(const TetMesh& mesh, const GeometryModel& geometry, const BoundaryProjector& projector, const DualZone& zone,
                      const BoundaryPatch& patch, std::uint32_t z) {
  PrimalNode node;
  node.zone = z;
  node.position = zone.centre;
  node.on = Classification{3, 0};
  if (!zone.corners.empty()) {
    const std::uint32_t v = zone.corners.front().value;
    node.position = geometry.vertices[v].position;
    node.on = Classification{0, v};
    return node;
  }
  double best = std::numeric_limits<double>::infinity();
  for (CurveId c : zone.sharp_curves) {
    // On the trimmed arc / face: a node off the model's face leaves a gap (a circle's other side).
    const ProjectionResult r = projector.project_on_trimmed_curve(c, zone.centre);
    if (r.distance < best) {
      best = r.distance;
      node.position = r.point;
      node.on = Classification{1, c.value};
    }
  }
  if (std::isfinite(best) || zone.dim == 3) return node;
  // The middle of its part of the boundary, on the surface there.
  Vec3 hit;
  if (patch.curved && norm(patch.normal) > 0.5 && geometry.face_surface.size() > 0) {
    const BoundaryFaceId f = patch_middle(mesh, patch, hit);
    if (f.valid() && f.index() < geometry.face_surface.size() && geometry.face_surface[f.index()].valid()) {
      const SurfaceId surface = geometry.face_surface[f.index()];
      node.position = projector.project_on_trimmed_surface(surface, hit).point;
      node.on = Classification{2, surface.value};
      return node;
    }
  }
  std::vector<std::uint32_t> surfaces;
  if (zone.dim == 2) surfaces = zone.entities;
  for (std::uint32_t id : zone.dim < 2 ? zone.entities : std::vector<std::uint32_t>{}) {
    const auto& curves = zone.dim == 0 ? geometry.vertices[id].curves : std::vector<CurveId>{CurveId(id)};
    for (CurveId c : curves)
      for (SurfaceId s : geometry.curves[c.index()].surfaces) surfaces.push_back(s.value);
  }
  std::sort(surfaces.begin(), surfaces.end());
  surfaces.erase(std::unique(surfaces.begin(), surfaces.end()), surfaces.end());
  for (std::uint32_t id : surfaces) {
    const ProjectionResult r = projector.project_on_trimmed_surface(SurfaceId(id), zone.centre);
    if (r.distance < best) {
      best = r.distance;
      node.position = r.point;
      node.on = Classification{2, id};
    }
  }
  return node;
}

template <std::size_t N>
Vec3 nodes_centre(const BlockStructure& blocks, const std::array<std::uint32_t, N>& nodes) {
  Vec3 sum{0, 0, 0};
  for (std::uint32_t n : nodes) sum = sum + blocks.nodes[n].position;
  return (1.0 / static_cast<double>(N)) * sum;
}

// A corner whose scaled Jacobian is within this of 0 is flat (nodes collinear, coplanar or nearly
// coincident): degenerate; below -kDegenerateCorner it is inverted. No mesh of such a block is valid:
// its hexes at that corner are as flat as the corner.
constexpr double kDegenerateCorner = 1e-3;

std::string node_where(const PrimalNode& n) {
  const char* dims[4] = {"vertex", "curve", "surface", "volume"};
  if (n.on.dim >= 3) return fmt::format("node {} inside at {}", n.zone, point_text(n.position));
  return fmt::format("node {} on {} {} at {}", n.zone, dims[n.on.dim], n.on.id, point_text(n.position));
}

// A sharp curve is concave when the part's inside spans more than 180 degrees around it: the face on
// one side rises above the other's outer plane. Read at the curve's first segment.
bool concave_curve(const TetMesh& mesh, const GeometryModel& geometry, std::uint32_t curve) {
  const GeomCurve& c = geometry.curves[curve];
  if (c.kind != CurveKind::sharp || c.segments.empty()) return false;
  const VertexId a = c.segments.front()[0], b = c.segments.front()[1];
  std::vector<BoundaryFaceId> faces;
  for (std::uint32_t f = 0; f < mesh.num_boundary_faces() && faces.size() < 2; ++f) {
    const auto v = mesh.boundary_face_vertices(BoundaryFaceId(f));
    const bool has_a = v[0] == a || v[1] == a || v[2] == a, has_b = v[0] == b || v[1] == b || v[2] == b;
    if (has_a && has_b) faces.push_back(BoundaryFaceId(f));
  }
  if (faces.size() < 2) return false;
  const Vec3 m = 0.5 * (mesh.point(a) + mesh.point(b));
  const auto v = mesh.boundary_face_vertices(faces[1]);
  const Vec3 c1 = (1.0 / 3.0) * (mesh.point(v[0]) + mesh.point(v[1]) + mesh.point(v[2]));
  return dot(c1 - m, mesh.boundary_face_normal(faces[0])) > 0;
}

// The problem of a block whose worst corner is flat (degenerate: collinear or coplanar nodes, typically
// a missing mirror sheet at a concave curve) or turned inside out (inverted).
std::string corner_problem(const TetMesh& mesh, const GeometryModel& geometry, const BlockStructure& out,
                           const DualStructure& dual, std::uint32_t b) {
  const Block& block = out.blocks[b];
  int worst = 0;
  double worst_j = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 8; ++i) {
    const auto& nb = kHexCornerNeighbours[i];
    const Vec3 p = out.nodes[block.nodes[i]].position;
    const Vec3 e0 = out.nodes[block.nodes[nb[0]]].position - p, e1 = out.nodes[block.nodes[nb[1]]].position - p,
               e2 = out.nodes[block.nodes[nb[2]]].position - p;
    const double l = norm(e0) * norm(e1) * norm(e2);
    const double j = l > 0 ? dot(cross(e0, e1), e2) / l : 0.0;
    if (j < worst_j) worst_j = j, worst = i;
  }
  const auto& nb = kHexCornerNeighbours[worst];
  std::string nodes;
  for (int k : {worst, nb[0], nb[1], nb[2]})
    nodes += (nodes.empty() ? "" : "; ") + node_where(out.nodes[block.nodes[k]]);
  const std::string head = fmt::format("block {} (dual node {} at {})", b, block.dual_node,
                                       point_text(dual.nodes[block.dual_node].centre));
  if (worst_j < -kDegenerateCorner)
    return fmt::format("{} is inverted: its corner at node {} has scaled Jacobian {:.3g} ({})", head,
                       block.nodes[worst], worst_j, nodes);
  std::string advice = "move one of the sheets so that the nodes spread out";
  for (int k : {worst, nb[0], nb[1], nb[2]}) {
    const PrimalNode& n = out.nodes[block.nodes[k]];
    std::vector<std::uint32_t> curves;
    if (n.on.dim == 1) curves.push_back(n.on.id);
    if (n.on.dim == 0)
      for (CurveId c : geometry.vertices[n.on.id].curves) curves.push_back(c.value);
    for (std::uint32_t c : curves)
      if (concave_curve(mesh, geometry, c)) {
        advice = fmt::format("node {} lies on concave curve {}: the sheet that continues one of the faces meeting there "
                             "across the part (its mirror sheet) is missing; add it",
                             n.zone, c);
        break;
      }
  }
  return fmt::format("{} is degenerate: its corner at node {} is flat (scaled Jacobian {:.2g}: nodes collinear or coplanar: "
                     "{}); {}",
                     head, block.nodes[worst], worst_j, nodes, advice);
}

// Interior block edges are straight and interior faces bilinear in the hex mesh: a sample of one
// that lies outside the part (farther than kOutsideShare of its length from the boundary) means the
// block spans a hole or an opening, and its hexes fold there however the corners look.
constexpr double kOutsideShare = 0.05;

void outside_problems(const TetLocator& locator, const BoundaryProjector& projector, const DualStructure& dual,
                      BlockStructure& out) {
  auto outside_by = [&](const Vec3& p, double scale) {
    if (locator.inside(p)) return false;
    return projector.project_on_boundary_facets(p).distance > kOutsideShare * scale;
  };
  for (const BlockEdge& edge : out.edges) {
    if (edge.on.dim != 3) continue;
    const Vec3 a = out.nodes[edge.nodes[0]].position, b = out.nodes[edge.nodes[1]].position;
    for (double t : {0.25, 0.5, 0.75}) {
      const Vec3 p = (1 - t) * a + t * b;
      if (!outside_by(p, norm(b - a))) continue;
      out.conformity_problems.push_back(fmt::format(
          "block edge ({}, {}) from {} to {} passes outside the part at {}: its blocks span a hole or an opening there; "
          "add a sheet that splits them along it (a block edge must run through material)",
          edge.nodes[0], edge.nodes[1], point_text(a), point_text(b), point_text(p)));
      break;
    }
  }
  for (std::uint32_t b = 0; b < out.blocks.size(); ++b) {
    const Block& block = out.blocks[b];
    const Vec3 c = nodes_centre(out, block.nodes);
    double diagonal = 0;
    for (int i = 0; i < 8; ++i) diagonal = std::max(diagonal, norm(out.nodes[block.nodes[i]].position - c));
    if (outside_by(c, 2 * diagonal))
      out.conformity_problems.push_back(fmt::format(
          "block {} (dual node {} at {}) has its centre {} outside the part: it spans a hole or an opening; add a sheet "
          "through it",
          b, block.dual_node, point_text(dual.nodes[block.dual_node].centre), point_text(c)));
  }
}

// One block per topology block, its nodes the zones' primal nodes (same index).
void blocks_from_topology(const BlockTopology& topology, BlockStructure& out) {
  for (const TopologyBlock& t : topology.blocks) {
    Block block;
    block.dual_node = t.dual_node;
    block.nodes = t.zones;  // a primal node per zone, same index
    std::array<Vec3, 8> corners;
    for (int i = 0; i < 8; ++i) corners[i] = out.nodes[block.nodes[i]].position;
    block.min_corner_jacobian = hex_min_scaled_jacobian(corners);
    out.blocks.push_back(block);
  }
}

// The blocks' faces and edges, shared by key; a face of more than two blocks is a conformity problem.
void collect_faces_and_edges(BlockStructure& out) {
  std::map<std::array<std::uint32_t, 4>, std::uint32_t> face_index;
  std::map<std::array<std::uint32_t, 2>, std::uint32_t> edge_index;
  for (std::uint32_t b = 0; b < out.blocks.size(); ++b) {
    const Block& block = out.blocks[b];
    for (const auto& f : kHexFaces) {
      std::array<std::uint32_t, 4> nodes{block.nodes[f[0]], block.nodes[f[1]], block.nodes[f[2]], block.nodes[f[3]]};
      auto key = nodes;
      std::sort(key.begin(), key.end());
      auto [it, inserted] = face_index.try_emplace(key, static_cast<std::uint32_t>(out.faces.size()));
      if (inserted) {
        BlockFace face;
        face.nodes = nodes;
        face.blocks[0] = b;
        out.faces.push_back(face);
      } else {
        BlockFace& face = out.faces[it->second];
        if (face.blocks[1] == kInvalidIndex)
          face.blocks[1] = b;
        else
          out.conformity_problems.push_back(fmt::format("block face ({}, {}, {}, {}) at {} is shared by more than two blocks",
                                                        nodes[0], nodes[1], nodes[2], nodes[3],
                                                        point_text(nodes_centre(out, nodes))));
      }
    }
    for (const auto& e : kHexEdges) {
      std::array<std::uint32_t, 2> key{std::min(block.nodes[e[0]], block.nodes[e[1]]), std::max(block.nodes[e[0]], block.nodes[e[1]])};
      if (edge_index.try_emplace(key, static_cast<std::uint32_t>(out.edges.size())).second) out.edges.push_back({key, {}, {}});
    }
  }
}

// Each face of one block on the surface its four nodes share, or on a smooth group of surfaces;
// else a gap (a conformity problem). Faces of two blocks are interior.
void classify_faces(const TetMesh& mesh, const GeometryModel& geometry, const BoundaryProjector& projector,
                    BlockStructure& out) {
  // The outer normal of the boundary at a primal node (the nearest boundary face's).
  // Averaged over the faces around the nearest one's vertices: one facet of a coarse round is off by
  // tens of degrees.
  std::vector<std::vector<std::uint32_t>> vertex_faces(mesh.num_vertices());
  for (std::uint32_t f = 0; f < mesh.num_boundary_faces(); ++f)
    for (VertexId v : mesh.boundary_face_vertices(BoundaryFaceId(f))) vertex_faces[v.index()].push_back(f);
  const std::function<Vec3(std::uint32_t)> boundary_normal = [&](std::uint32_t node) {
    const BoundaryProjectionResult nearest = projector.project_on_boundary_facets(out.nodes[node].position);
    if (!nearest.face.valid()) return Vec3{0, 0, 0};
    Vec3 n{0, 0, 0};
    for (VertexId v : mesh.boundary_face_vertices(nearest.face))
      for (std::uint32_t f : vertex_faces[v.index()]) n = n + mesh.boundary_face_normal(BoundaryFaceId(f));
    return norm(n) > 0 ? (1.0 / norm(n)) * n : n;
  };
  std::vector<std::uint32_t> s0, c0;
  for (BlockFace& face : out.faces) {
    face.on = Classification{3, 0};
    if (face.blocks[1] != kInvalidIndex) continue;
    std::vector<std::uint32_t> common;
    for (int k = 0; k < 4; ++k) {
      entities_of(geometry, out.nodes[face.nodes[k]].on, s0, c0);
      common = k == 0 ? s0 : intersect(common, s0);
    }
    if (common.size() >= 1) {
      face.on = Classification{2, common.front()};
      face.surfaces = {common.front()};
    } else if (const auto group = smooth_group(geometry, out.nodes, face.nodes, boundary_normal); !group.empty()) {
      face.on = Classification{2, group.front()};
      face.surfaces = group;
    } else {
      out.conformity_problems.push_back(fmt::format(
          "block face ({}, {}, {}, {}) of block {} at {} bounds only one block but lies on no surface: the blocks leave "
          "a gap",
          face.nodes[0], face.nodes[1], face.nodes[2], face.nodes[3], face.blocks[0], point_text(nodes_centre(out, face.nodes))));
    }
  }
}

// Edges: on a curve both ends share; else on the surface of a boundary face holding them; else interior.
void classify_edges(const TetMesh& mesh, const GeometryModel& geometry, BlockStructure& out) {
  std::map<std::array<std::uint32_t, 2>, std::uint32_t> edge_surface;  // edge -> boundary face holding it
  for (std::uint32_t f = 0; f < out.faces.size(); ++f) {
    const BlockFace& face = out.faces[f];
    if (face.on.dim != 2) continue;
    for (int k = 0; k < 4; ++k) {
      const std::uint32_t a = face.nodes[k], b = face.nodes[(k + 1) % 4];
      auto [it, inserted] = edge_surface.try_emplace({std::min(a, b), std::max(a, b)}, f);
      // Prefer a face on one surface: the edge then lies on it.
      if (!inserted && out.faces[it->second].surfaces.size() > face.surfaces.size()) it->second = f;
    }
  }
  // A curve joining the two end vertices of an edge is that edge only when it goes the short way: a
  // tube's end circle cut by a plate runs from one side of the plate round the tube to the other,
  // while the block edge crosses the plate's end face (the curve's discrete length against the chord).
  std::vector<double> curve_length(geometry.curves.size(), -1.0);
  auto long_way_round = [&](std::uint32_t c, const BlockEdge& edge) {
    const PrimalNode& a = out.nodes[edge.nodes[0]];
    const PrimalNode& b = out.nodes[edge.nodes[1]];
    const GeomCurve& curve = geometry.curves[c];
    if (a.on.dim != 0 || b.on.dim != 0 || curve.vertices.size() != 2) return false;
    const bool ends = (curve.vertices[0].value == a.on.id && curve.vertices[1].value == b.on.id) ||
                      (curve.vertices[0].value == b.on.id && curve.vertices[1].value == a.on.id);
    if (!ends) return false;
    if (curve_length[c] < 0) {
      curve_length[c] = 0;
      for (const auto& seg : curve.segments) curve_length[c] += norm(mesh.point(seg[1]) - mesh.point(seg[0]));
    }
    return curve_length[c] > kLongWayRound * norm(b.position - a.position);
  };
  std::vector<std::uint32_t> s0, c0, s1, c1;
  for (BlockEdge& edge : out.edges) {
    entities_of(geometry, out.nodes[edge.nodes[0]].on, s0, c0);
    entities_of(geometry, out.nodes[edge.nodes[1]].on, s1, c1);
    auto curves = intersect(c0, c1);
    curves.erase(std::remove_if(curves.begin(), curves.end(), [&](std::uint32_t c) { return long_way_round(c, edge); }),
                 curves.end());
    auto surface = edge_surface.find(edge.nodes);
    edge.entities.clear();
    if (!curves.empty() && surface != edge_surface.end()) {
      edge.on = Classification{1, curves.front()};
      edge.entities = {curves.front()};
    } else if (const auto chain = curve_chain(geometry, c0, c1); chain[0] != chain[1] && surface != edge_surface.end()) {
      edge.on = Classification{1, chain[0]};
      edge.entities = {chain[0], chain[1]};
    } else if (surface != edge_surface.end()) {
      const BlockFace& face = out.faces[surface->second];
      // On one surface both ends touch when there is one; else the face's smooth group.
      const auto both = intersect(s0, s1);
      for (std::uint32_t s : face.surfaces)
        if (edge.entities.empty() && std::binary_search(both.begin(), both.end(), s)) edge.entities = {s};
      if (edge.entities.empty()) edge.entities = face.surfaces;
      edge.on = Classification{2, edge.entities.front()};
    } else
      edge.on = Classification{3, 0};
  }
}

}  // namespace

double hex_min_scaled_jacobian(const std::array<Vec3, 8>& p) {
  double worst = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 8; ++i) {
    const auto& nb = kHexCornerNeighbours[i];
    const Vec3 a = p[nb[0]] - p[i], b = p[nb[1]] - p[i], c = p[nb[2]] - p[i];
    const double la = norm(a), lb = norm(b), lc = norm(c);
    const double j = la > 0 && lb > 0 && lc > 0 ? dot(cross(a, b), c) / (la * lb * lc) : 0.0;
    worst = std::min(worst, j);
  }
  return worst;
}

std::vector<double> hex_min_scaled_jacobians(const std::vector<Vec3>& points,
                                             const std::vector<std::array<std::uint32_t, 8>>& hexes) {
  std::vector<double> sj(hexes.size());
  for (std::size_t h = 0; h < hexes.size(); ++h) {
    std::array<Vec3, 8> c;
    for (int i = 0; i < 8; ++i) c[i] = points[hexes[h][i]];
    sj[h] = hex_min_scaled_jacobian(c);
  }
  return sj;
}

std::size_t BlockStructure::used_nodes() const {
  std::vector<std::uint32_t> used;
  for (const Block& b : blocks) used.insert(used.end(), b.nodes.begin(), b.nodes.end());
  std::sort(used.begin(), used.end());
  return static_cast<std::size_t>(std::unique(used.begin(), used.end()) - used.begin());
}

std::size_t BlockStructure::boundary_faces() const {
  return static_cast<std::size_t>(
      std::count_if(faces.begin(), faces.end(), [](const BlockFace& f) { return f.blocks[1] == kInvalidIndex; }));
}

Expected<BlockStructure> extract_blocks(const TetMesh& mesh, const GeometryModel& geometry,
                                        const BoundaryProjector& projector, const std::vector<SheetRef>& sheets,
                                        const DualStructure& dual) {
  return extract_blocks(mesh, geometry, projector, dual, assemble_block_topology(mesh, sheets, dual));
}

Expected<BlockStructure> extract_blocks(const TetMesh& mesh, const GeometryModel& geometry,
                                        const BoundaryProjector& projector, const DualStructure& dual,
                                        const BlockTopology& topology, const TetLocator* locator) {
  BlockStructure out;
  out.nodes.reserve(dual.zones.size());
  const std::vector<BoundaryPatch> patches = boundary_patches(mesh, dual);
  for (std::uint32_t z = 0; z < dual.zones.size(); ++z)
    out.nodes.push_back(place_node(mesh, geometry, projector, dual.zones[z], patches[z], z));

  if (!topology.problems.empty()) {
    const Violation& first = topology.problems.front();
    return input_error(fmt::format("the dual structure gives no blocks ({} problem{}; first, rule {}: {})",
                                   topology.problems.size(), topology.problems.size() > 1 ? "s" : "", first.rule,
                                   first.message));
  }
  blocks_from_topology(topology, out);
  collect_faces_and_edges(out);
  classify_faces(mesh, geometry, projector, out);
  classify_edges(mesh, geometry, out);

  out.min_corner_jacobian = out.blocks.empty() ? 0 : std::numeric_limits<double>::infinity();
  for (const Block& b : out.blocks) out.min_corner_jacobian = std::min(out.min_corner_jacobian, b.min_corner_jacobian);
  for (const Block& b : out.blocks)
    if (b.min_corner_jacobian <= kDegenerateCorner)
      out.conformity_problems.push_back(corner_problem(mesh, geometry, out, dual, static_cast<std::uint32_t>(&b - out.blocks.data())));
  if (locator) outside_problems(*locator, projector, dual, out);
  out.conforming = out.conformity_problems.empty();
  return out;
}

}  // namespace dualblock
