// Algorithm 1 of the paper (dual sheet creation by breadth-first waves) with the control filters,
// singular tet handling and the symbolic perturbation of cuts through vertices.
//
// How the sheet is represented while it grows. A sheet part (a "layer") separates vertices into a
// positive side (where its normal points) and a negative side. Every vertex the sheet comes near gets
// a side once, recorded with the wave and the normal that set it; later tets read it back. A mesh
// edge is cut by the layer exactly when its two vertices got different sides, so the tets around a
// cut edge all hold a piece, every face holds 0 or 2 cuts of a piece, and pieces of neighbouring
// tets share their cuts: the surface is watertight by construction. A side is set by a face trace
// (Algorithm 2): from a known cut on edge (a, b) of face (a, b, c) the trace leaves through (a, c)
// or (b, c), which puts c on the side of b or a. When it leaves through c itself (within
// vertex_snap), c goes to the positive side of the sheet -- the same rule in every face around c,
// so all its edges agree -- and the cut is clamped into (0, 1). The mesh is never modified.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <unordered_set>

#include <fmt/format.h>

#include "dualblock/frame/frame_math.h"
#include "dualblock/sheets/sheet_engine.h"

namespace dualblock {

const char* to_string(SheetKind kind) {
  switch (kind) {
    case SheetKind::field: return "field";
    case SheetKind::boundary: return "boundary";
    case SheetKind::plane: return "plane";
  }
  return "field";
}

const char* to_string(SheetStop::Reason reason) {
  switch (reason) {
    case SheetStop::Reason::singular_point: return "singular_point";
    case SheetStop::Reason::singular_line: return "singular_line";
    case SheetStop::Reason::boundary_layer_end: return "boundary_layer_end";
    case SheetStop::Reason::wave_limit: return "wave_limit";
    case SheetStop::Reason::filtered: return "filtered";
    case SheetStop::Reason::layer_limit: return "layer_limit";
  }
  return "unknown";
}

std::vector<TetId> DualSheet::tets() const {
  std::vector<TetId> out;
  out.reserve(pieces.size());
  for (const SheetTetPiece& p : pieces) {
    if (out.empty() || out.back() != p.tet) out.push_back(p.tet);  // pieces are sorted by tet
  }
  return out;
}

TetId nearest_regular_tet(const TetMesh& mesh, const SingularityGraph& singularities, TetId tet) {
  if (!tet.valid() || tet.index() >= mesh.num_tets()) return TetId();
  if (singularities.tet_class.size() != mesh.num_tets()) return TetId();
  auto regular = [&](TetId t) { return singularities.tet_class[t.index()] == TetSingularity::regular; };
  if (regular(tet)) return tet;
  const Vec3 c0 = mesh.tet_centroid(tet);
  std::unordered_set<std::uint32_t> seen{tet.value};
  std::vector<TetId> queue{tet};
  TetId best;
  double best_d = 1e300;
  for (std::size_t i = 0; i < queue.size(); ++i) {
    for (int f = 0; f < 4; ++f) {
      const TetId n = mesh.tet_neighbour(queue[i], f);
      if (!n.valid() || !seen.insert(n.value).second) continue;
      if (regular(n)) {
        const Vec3 d = mesh.tet_centroid(n) - c0;
        const double dd = dot(d, d);
        if (dd < best_d || (dd == best_d && n < best)) best_d = dd, best = n;
      } else {
        queue.push_back(n);
      }
    }
  }
  return best;
}

namespace sheet_detail {

std::string fmt_point(const Vec3& p) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", p[0], p[1], p[2]); }

Expected<TetId> locate_pick(const TetLocator& locator, const Vec3& point) {
  if (!(std::isfinite(point[0]) && std::isfinite(point[1]) && std::isfinite(point[2])))
    return input_error(fmt::format("picked point {} is not finite", fmt_point(point)));
  const TetId t = locator.locate(point);
  if (!locator.inside(point))
    return input_error(fmt::format("picked point {} is outside the mesh (nearest tet {})", fmt_point(point),
                                   t.valid() ? static_cast<long>(t.value) : -1L));
  return t;
}

namespace {

using Quat = Eigen::Quaterniond;


struct Cut {
  EdgeId edge;
  std::uint32_t layer = 0;
  double t = 0.5;  // from the edge's lower vertex
  Vec3 point{};
  Vec3 normal{};
  std::uint32_t wave = 0;
  std::uint32_t pred = kNone;      // the cut it was traced from
  std::uint32_t next = kNone;      // next cut on the same edge
  std::uint32_t alias_of = kNone;  // a cut shared into a new layer
  std::uint32_t creator = kNone;   // the piece that created it
  bool front = true;               // propagates (not dropped by the geometric filter)
};

struct Piece {
  TetId tet;
  std::uint32_t layer = 0;
  std::uint32_t index_in_tet = 0;
  Vec3 normal{};
  std::uint32_t wave = 0;
  std::array<std::uint32_t, 4> cuts{kNone, kNone, kNone, kNone};
  std::uint8_t num_cuts = 0;
  std::uint8_t signs = 0;  // bit k: local vertex k on the positive side
  std::uint32_t next = kNone;  // next piece in the same tet
  Vec3 geometric{};            // unit normal of its cut polygon towards the positive side (0: degenerate)
};

struct Side {
  std::uint32_t layer = 0;
  std::int8_t sign = 0;
  std::uint32_t wave = 0;
  Vec3 normal{};
  std::uint32_t next = kNone;
};

struct Candidate {
  std::uint32_t tet;
  std::uint32_t layer;
  std::uint32_t cut;
};

enum TetFlag : std::uint8_t { kStopped = 1 };

class Engine {
 public:
  Engine(const TetMesh& mesh, const FrameField& field, const SingularityGraph& sing, const SheetOptions& options,
         const BoundaryLayer* layer)
      : mesh_(mesh),
        field_(field),
        sing_(sing),
        opt_(options),
        layer_(layer),
        vertex_head_(mesh.num_vertices(), kNone),
        edge_head_(mesh.num_edges(), kNone),
        tet_head_(mesh.num_tets(), kNone),
        tet_flags_(mesh.num_tets(), 0) {
    snap_ = std::clamp(opt_.vertex_snap, 1e-12, 1e-3);
    clamp_ = 1e-3 * snap_;
    cos_line_ = std::cos(opt_.line_crossing_angle_deg * std::numbers::pi / 180.0);
    cos_self_ = std::cos(opt_.self_intersection_angle_deg * std::numbers::pi / 180.0);
  }

  DualSheet run(const StartSpec& start);

 private:
  // Angles of the requested direction to the frame's axes at the pick; a warning when the two
  // closest are nearly as close (a field sheet could follow either).
  void measure_start_axes(const Quat& frame, const Vec3& dir, SheetKind kind) {
    start_direction_ = dir;
    if (fixed_normal_) {
      start_angle_ = 0, start_next_angle_ = 90;
      return;
    }
    const Eigen::Matrix3d m = frame.toRotationMatrix();
    std::array<std::pair<double, Vec3>, 3> axes;
    for (int k = 0; k < 3; ++k) {
      const Vec3 a{m(0, k), m(1, k), m(2, k)};
      const double c = dot(a, dir);
      axes[k] = {std::acos(std::clamp(std::abs(c), 0.0, 1.0)) * 180.0 / std::numbers::pi, c < 0 ? -1.0 * a : a};
    }
    std::sort(axes.begin(), axes.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    start_angle_ = axes[0].first, start_next_angle_ = axes[1].first;
    for (int k = 0; k < 3; ++k) start_axes_[k] = axes[k].second;
    if (kind == SheetKind::field && axes[1].first - axes[0].first < opt_.ambiguous_axis_deg)
      warnings_.push_back(fmt::format(
          "the direction {} lies between two frame axes at the pick: {:.1f} deg from the axis taken {} and {:.1f} "
          "deg from the next one {}; the sheet follows the first: give a direction closer to the axis meant",
          fmt_point(dir), axes[0].first, fmt_point(axes[0].second), axes[1].first, fmt_point(axes[1].second)));
  }

  // ---- lookups
  const Side* side(VertexId v, std::uint32_t layer) const {
    for (std::uint32_t i = vertex_head_[v.index()]; i != kNone; i = sides_[i].next)
      if (sides_[i].layer == layer) return &sides_[i];
    return nullptr;
  }
  void set_side(VertexId v, std::uint32_t layer, int sign, std::uint32_t wave, const Vec3& normal) {
    Side s;
    s.layer = layer, s.sign = static_cast<std::int8_t>(sign), s.wave = wave, s.normal = normal;
    s.next = vertex_head_[v.index()];
    vertex_head_[v.index()] = static_cast<std::uint32_t>(sides_.size());
    sides_.push_back(s);
  }
  std::uint32_t find_cut(EdgeId e, std::uint32_t layer) const {
    for (std::uint32_t i = edge_head_[e.index()]; i != kNone; i = cuts_[i].next)
      if (cuts_[i].layer == layer) return i;
    return kNone;
  }
  bool has_piece(TetId t, std::uint32_t layer) const {
    for (std::uint32_t i = tet_head_[t.index()]; i != kNone; i = pieces_[i].next)
      if (pieces_[i].layer == layer) return true;
    return false;
  }
  // t in [0,1] from the lower vertex; clamped into [clamp_, 1 - clamp_].
  std::uint32_t add_cut(EdgeId e, std::uint32_t layer, double t, const Vec3& normal, std::uint32_t wave,
                        std::uint32_t pred) {
    Cut c;
    c.edge = e, c.layer = layer, c.wave = wave, c.pred = pred, c.creator = static_cast<std::uint32_t>(pieces_.size());
    c.t = std::clamp(t, clamp_, 1 - clamp_);
    if (!(c.t == c.t)) c.t = 0.5;
    const auto ev = mesh_.edge_vertices(e);
    c.point = (1 - c.t) * mesh_.point(ev[0]) + c.t * mesh_.point(ev[1]);
    c.normal = normal;
    // Append at the end of the edge's list (creation order = piece order on the edge).
    const auto id = static_cast<std::uint32_t>(cuts_.size());
    std::uint32_t* link = &edge_head_[e.index()];
    while (*link != kNone) link = &cuts_[*link].next;
    *link = id;
    cuts_.push_back(c);
    return id;
  }

  void add_stop(SheetStop::Reason reason, TetId t, std::uint32_t entity, const std::string& message) {
    tet_flags_[t.index()] |= kStopped;
    if (reason != SheetStop::Reason::boundary_layer_end) stopped_ = true;
    for (SheetStop& s : stops_) {
      if (s.reason == reason && s.singular_entity == entity) {
        ++s.tets;
        return;
      }
    }
    SheetStop s{reason, t, entity, mesh_.tet_centroid(t), message, 1};
    stops_.push_back(std::move(s));
  }

  // Unit normal of the piece's cut polygon, oriented to the positive side; zero when degenerate.
  Vec3 geometric_normal(TetId t, std::uint8_t signs, const std::array<std::uint32_t, 6>& at) const {
    std::array<int, 4> le{};
    const int n = polygon_cycle(signs, le);
    if (n == 0) return {};
    std::array<Vec3, 4> x;
    double size = 0;
    for (int k = 0; k < n; ++k) {
      if (at[le[k]] == kNone) return {};
      x[k] = cuts_[at[le[k]]].point;
    }
    Vec3 area{};
    for (int k = 1; k + 1 < n; ++k) area = area + cross(x[k] - x[0], x[k + 1] - x[0]);
    for (int k = 1; k < n; ++k) size = std::max(size, dot(x[k] - x[0], x[k] - x[0]));
    const double a = norm(area);
    if (!(a > 1e-6 * size)) return {};  // a sliver: no reliable plane
    // From the mean of the negative vertices to the mean of the positive ones.
    Vec3 pos{}, neg{};
    int np = 0;
    for (int k = 0; k < 4; ++k) {
      const Vec3& pk = mesh_.point(mesh_.tet_vertex(t, k));
      if ((signs >> k) & 1) pos = pos + pk, ++np;
      else neg = neg + pk;
    }
    const Vec3 side = (1.0 / np) * pos - (1.0 / (4 - np)) * neg;
    return (dot(area, side) < 0 ? -1.0 / a : 1.0 / a) * area;
  }

  void cut_first_tet(const StartSpec& start);
  void process(const Candidate& c, std::uint32_t wave);
  void cut_tet(TetId t, std::uint32_t layer, std::uint32_t src, bool plane_mode, std::uint32_t wave);
  void queue_from(std::uint32_t cut, TetId except);
  void check_closure();
  DualSheet output(const StartSpec& start);

  const TetMesh& mesh_;
  const FrameField& field_;
  const SingularityGraph& sing_;
  const SheetOptions& opt_;
  const BoundaryLayer* layer_;
  double snap_ = 1e-9;   // a cut this close to a vertex (relative) goes through it
  double clamp_ = 1e-12;  // cuts are clamped into [clamp_, 1 - clamp_], well inside the snap band
  double cos_line_ = 0;
  double cos_self_ = 0;
  int zero_side_ = +1;  // the side of a vertex the sheet passes through
  std::uint32_t num_layers_ = 1;
  std::vector<std::uint32_t> child_;  // per layer: the layer its crossing fronts continue as

  std::vector<std::uint32_t> vertex_head_, edge_head_, tet_head_;
  std::vector<std::uint8_t> tet_flags_;
  std::vector<Cut> cuts_;
  std::vector<Piece> pieces_;
  std::vector<Side> sides_;
  std::vector<Candidate> next_;
  std::vector<SheetStop> stops_;
  std::vector<std::uint32_t> created_scratch_;
  std::size_t filtered_ = 0;
  std::size_t snapped_ = 0;
  std::size_t traces_ = 0, steps_ = 0, fallbacks_ = 0;
  std::size_t waves_ = 0;
  bool stopped_ = false;  // a stop that makes the sheet stopped was met
  bool partial_ = false;  // the loop ended there (end_at_first_stop)
  Vec3 start_normal_{};
  bool fixed_normal_ = false;  // plane sheets: every cut and piece carries the plane's normal
  Vec3 start_direction_{};
  double start_angle_ = 0, start_next_angle_ = 90;
  std::array<Vec3, 3> start_axes_{};  // the frame's axes at the pick, closest to the direction first
  std::vector<std::string> warnings_;
};

void Engine::queue_from(std::uint32_t cut, TetId except) {
  const Cut& c = cuts_[cut];
  if (!c.front) return;
  for (TetId t : mesh_.edge_tets(c.edge)) {
    if (t == except || has_piece(t, c.layer) || (tet_flags_[t.index()] & kStopped)) continue;
    next_.push_back({t.value, c.layer, cut});
  }
}

void Engine::cut_first_tet(const StartSpec& start) {
  const TetId t = start.tet;
  const auto v = mesh_.tet_vertices(t);
  std::array<Quat, 4> q;
  for (int i = 0; i < 4; ++i) q[i] = field_.rotations[v[i].index()];
  std::array<double, 4> w{0.25, 0.25, 0.25, 0.25};
  if (!start.at_centre) w = interpolation_weights(mesh_, start.tet, start.point);
  const Quat fc = interpolate_frames(q, w);
  const Vec3 dir = normalized(start.direction);
  // A plane sheet's normal is the plane's everywhere: the singular-line test reads it, not the field.
  const Vec3 n0 = fixed_normal_ ? dir : closest_axis(fc, dir);
  start_normal_ = n0;
  measure_start_axes(fc, dir, start.kind);
  // Signed distances to the plane through the start point; a vertex on it goes to zero_side_.
  std::array<double, 4> d;
  double len = 0;
  for (int i = 0; i < 4; ++i) d[i] = dot(n0, mesh_.point(v[i]) - start.point);
  for (int e = 0; e < 6; ++e) {
    const auto& lv = kLocalEdgeVertices[e];
    len = std::max(len, norm(mesh_.point(v[lv[0]]) - mesh_.point(v[lv[1]])));
  }
  std::array<int, 4> sg;
  auto classify = [&] {
    int plus = 0;
    for (int i = 0; i < 4; ++i) {
      if (layer_) {
        sg[i] = layer_->vertex_in(mesh_, v[i]) ? 1 : -1;  // boundary sheet: the surface side is positive
      } else {
        sg[i] = std::abs(d[i]) <= snap_ * len ? zero_side_ : (d[i] > 0 ? 1 : -1);
      }
      plus += sg[i] > 0;
    }
    return plus;
  };
  int plus = classify();
  if (!layer_ && (plus == 0 || plus == 4)) {
    // The plane only touches the tet (through a face, an edge or a vertex): put the sheet on the
    // other side of the vertices it passes through, so that it crosses the tet.
    zero_side_ = -zero_side_;
    plus = classify();
  }
  for (int i = 0; i < 4; ++i) set_side(v[i], 0, sg[i], 0, n0);
  Piece piece;
  piece.tet = t, piece.layer = 0, piece.normal = n0, piece.wave = 0;
  for (int e = 0; e < 6; ++e) {
    const int i = kLocalEdgeVertices[e][0], j = kLocalEdgeVertices[e][1];
    if (sg[i] == sg[j]) continue;
    const EdgeId edge = mesh_.tet_edge(t, e);
    double tau = layer_ ? layer_->cut_parameter(v[i], v[j]) : d[i] / (d[i] - d[j]);  // from i to j
    if (!(tau == tau)) tau = 0.5;
    if (!layer_ && (std::abs(d[i]) <= snap_ * len || std::abs(d[j]) <= snap_ * len)) ++snapped_;
    const bool i_low = mesh_.edge_vertices(edge)[0] == v[i];
    const double t_low = i_low ? tau : 1 - tau;
    const auto ev = mesh_.edge_vertices(edge);
    const Quat qe = interpolate_frames(field_.rotations[ev[0].index()], field_.rotations[ev[1].index()],
                                       std::clamp(t_low, 0.0, 1.0));
    const std::uint32_t c = add_cut(edge, 0, t_low, fixed_normal_ ? n0 : closest_axis(qe, n0), 0, kNone);
    piece.cuts[piece.num_cuts++] = c;
  }
  for (int i = 0; i < 4; ++i) piece.signs |= static_cast<std::uint8_t>((sg[i] > 0) << i);
  {
    std::array<std::uint32_t, 6> at;
    for (int e = 0; e < 6; ++e) at[e] = find_cut(mesh_.tet_edge(t, e), 0);
    piece.geometric = geometric_normal(t, piece.signs, at);
  }
  pieces_.push_back(piece);
  tet_head_[t.index()] = 0;
  for (int k = 0; k < piece.num_cuts; ++k) queue_from(piece.cuts[k], t);
}

void Engine::process(const Candidate& cand, std::uint32_t wave) {
  const TetId t(cand.tet);
  std::uint32_t layer = cand.layer;
  std::uint32_t src = cand.cut;
  if (has_piece(t, layer) || (tet_flags_[t.index()] & kStopped)) return;
  const Vec3 n_in = cuts_[src].normal;
  if (layer_ && !layer_->contains(mesh_, t)) {
    add_stop(SheetStop::Reason::boundary_layer_end, t, kNone,
             fmt::format("boundary sheet ends at its layer's border, first at tet {} {}", t.value,
                         fmt_point(mesh_.tet_centroid(t))));
    return;
  }
  const TetSingularity cls = sing_.tet_class[t.index()];
  bool plane_mode = false;
  if (cls != TetSingularity::regular && sing_.spurious_tet(t)) {
    plane_mode = true;  // a spurious line or point (too small to be the part's): crossed, the normal carried
  } else if (cls == TetSingularity::point) {
    const std::uint32_t p = sing_.tet_point[t.index()];
    const Vec3 at = p < sing_.points.size() ? sing_.points[p].position : mesh_.tet_centroid(t);
    add_stop(SheetStop::Reason::singular_point, t, p,
             fmt::format("front stopped at singular point {} {} (tet {}): a sheet passes beside the meeting point "
                         "of singular lines, never through it; move the pick or take another axis",
                         p == kNone ? -1 : static_cast<long>(p), fmt_point(at), t.value));
    return;
  }
  if (!plane_mode && (cls == TetSingularity::line || cls == TetSingularity::line_end)) {
    const std::uint32_t l = sing_.tet_line[t.index()];
    double c = 0;
    if (l < sing_.lines.size()) c = std::abs(dot(n_in, normalized(sing_.lines[l].direction)));
    if (c >= cos_line_ && l < sing_.lines.size()) {
      plane_mode = true;  // the frame is not interpolable here: carry the normal across unchanged
    } else {
      const double angle = std::acos(std::clamp(c, 0.0, 1.0)) * 180.0 / std::numbers::pi;
      // A boundary sheet has no axis to choose: its distance to the surface is what moves it.
      const char* advice = fixed_normal_
                               ? "the plane runs along the line; move the plane beside the line, or turn its normal "
                                 "towards the line (a sheet crosses a line it is normal to)"
                           : layer_ ? "the layer runs along the line; give the boundary sheet an 'offset' that passes "
                                      "between the line and the surface or beyond the line, or load a finer mesh"
                                    : "the sheet runs along the line; move the pick so it passes beside the line, or "
                                      "take the axis along the line (a sheet crosses a line it is normal to)";
      add_stop(SheetStop::Reason::singular_line, t, l,
               fmt::format("front stopped at singular line {} (tet {} {}): {} normal {:.1f} deg from the line, "
                           "more than {:.1f}: {}",
                           l == kNone ? -1 : static_cast<long>(l), t.value, fmt_point(mesh_.tet_centroid(t)),
                           fixed_normal_ ? "plane" : "sheet", angle, opt_.line_crossing_angle_deg, advice));
      return;
    }
  }
  // Another part of the sheet already crosses this tet with a close normal, or two parts already do:
  // the fronts merge.
  int held = 0;
  for (std::uint32_t i = tet_head_[t.index()]; i != kNone; i = pieces_[i].next, ++held)
    if (dot(pieces_[i].normal, n_in) >= cos_self_) return;
  if (held >= 2) return;
  // Topological filter: a vertex side set by a wave <= wave + 1 - lambda_t (not by this wave's
  // neighbours) with a normal more than self_intersection_angle_deg away belongs to another part of
  // the sheet, which this front is crossing: it continues as a new layer.
  if (opt_.topological_filter > 0 && !layer_) {
    bool crossing = false;
    for (int i = 0; i < 4 && !crossing; ++i) {
      const Side* s = side(mesh_.tet_vertex(t, i), layer);
      crossing = s && s->wave + static_cast<std::uint32_t>(opt_.topological_filter) <= wave + 1 &&
                 dot(s->normal, n_in) < cos_self_;
    }
    if (crossing) {
      // The front goes on as the child layer of its layer (one per layer: every front of it that
      // crosses another part continues there), up to max_layers.
      if (child_.size() < num_layers_) child_.resize(num_layers_, kNone);
      if (child_[layer] == kNone) {
        if (num_layers_ >= std::max<std::size_t>(opt_.max_layers, 1)) {
          add_stop(SheetStop::Reason::layer_limit, t, kNone,
                   fmt::format("the sheet crosses itself more than max_layers ({}) times (it winds around a "
                               "region the field turns in); a front stopped at tet {} {}",
                               opt_.max_layers, t.value, fmt_point(mesh_.tet_centroid(t))));
          return;
        }
        child_[layer] = num_layers_++;
        child_.resize(num_layers_, kNone);
      }
      const std::uint32_t fresh = child_[layer];
      if (has_piece(t, fresh)) return;
      const Cut incoming = cuts_[src];
      const auto ev = mesh_.edge_vertices(incoming.edge);
      // The incoming cut's sides, carried into the child layer unless it has its own already.
      std::array<int, 2> sign{0, 0};
      for (int k = 0; k < 2; ++k) {
        const Side* c = side(ev[k], fresh);
        sign[k] = c ? c->sign : 0;
      }
      const Side* s0 = side(ev[0], layer);
      const int old0 = s0 ? s0->sign : zero_side_;
      if (sign[0] == 0 && sign[1] == 0) sign = {old0, -old0};
      else if (sign[0] == 0) sign[0] = -sign[1];
      else if (sign[1] == 0) sign[1] = -sign[0];
      if (sign[0] == sign[1]) return;  // the child layer does not cross this edge: the fronts merge here
      for (int k = 0; k < 2; ++k)
        if (!side(ev[k], fresh)) set_side(ev[k], fresh, sign[k], wave, n_in);
      std::uint32_t id = find_cut(incoming.edge, fresh);
      if (id == kNone) {
        // The incoming cut, shared into the child layer (one point in the display surface).
        Cut alias = incoming;
        alias.layer = fresh, alias.alias_of = incoming.alias_of == kNone ? src : incoming.alias_of, alias.next = kNone;
        alias.front = true;
        id = static_cast<std::uint32_t>(cuts_.size());
        std::uint32_t* link = &edge_head_[alias.edge.index()];
        while (*link != kNone) link = &cuts_[*link].next;
        *link = id;
        cuts_.push_back(alias);
      }
      layer = fresh, src = id;
    }
  }
  cut_tet(t, layer, src, plane_mode, wave);
}

void Engine::cut_tet(TetId t, std::uint32_t layer, std::uint32_t src, bool plane_mode, std::uint32_t wave) {
  const auto v = mesh_.tet_vertices(t);
  std::array<Vec3, 4> x;
  for (int i = 0; i < 4; ++i) x[i] = mesh_.point(v[i]);
  std::array<int, 4> sg{0, 0, 0, 0};
  for (int i = 0; i < 4; ++i)
    if (const Side* s = side(v[i], layer)) sg[i] = s->sign;
  std::array<EdgeId, 6> edges;
  std::array<std::uint32_t, 6> ec;
  for (int e = 0; e < 6; ++e) edges[e] = mesh_.tet_edge(t, e), ec[e] = find_cut(edges[e], layer);
  std::array<Quat, 4> q;  // only the face traces read them (not a boundary sheet's level set)
  if (!plane_mode && !layer_) {
    q[0] = field_.rotations[v[0].index()];
    for (int i = 1; i < 4; ++i) q[i] = matched_image(q[0], field_.rotations[v[i].index()]);
  }
  const Vec3 n_src = cuts_[src].normal, p_src = cuts_[src].point;
  std::vector<std::uint32_t>& created = created_scratch_;
  created.clear();

  // Parameter of a cut along tet-local i -> j.
  auto param_from = [&](std::uint32_t cut, int i) {
    return mesh_.edge_vertices(cuts_[cut].edge)[0] == v[i] ? cuts_[cut].t : 1 - cuts_[cut].t;
  };
  auto make_cut = [&](int i, int j, double tau_ij, const Vec3& normal, std::uint32_t pred) {
    const int e = kLocalEdgeOf[i][j];
    const bool i_low = mesh_.edge_vertices(edges[e])[0] == v[i];
    ec[e] = add_cut(edges[e], layer, i_low ? tau_ij : 1 - tau_ij, normal, wave, pred);
    created.push_back(ec[e]);
  };
  auto edge_len = [&](int i, int j) { return norm(x[i] - x[j]); };
  // Plane through p with normal n: side of vertex c (zero_side_ within snap).
  auto plane_side = [&](const Vec3& p, const Vec3& n, int c, double len) {
    const double d = dot(n, x[c] - p);
    if (std::abs(d) <= snap_ * len) {
      ++snapped_;
      return zero_side_;
    }
    return d > 0 ? 1 : -1;
  };
  auto plane_tau = [&](const Vec3& p, const Vec3& n, int i, int j) {
    const double di = dot(n, x[i] - p), dj = dot(n, x[j] - p);
    const double tau = di / (di - dj);
    return (tau == tau && tau >= 0 && tau <= 1) ? tau : (std::abs(di) < std::abs(dj) ? 0.0 : 1.0);
  };

  if (layer_) {
    // Boundary sheet: the sides are the layer's (surface side positive), the cuts on its level set,
    // the normals the frame axes matched to the incoming one.
    for (int i = 0; i < 4; ++i) {
      if (sg[i] != 0) continue;
      sg[i] = layer_->vertex_in(mesh_, v[i]) ? 1 : -1;
      set_side(v[i], layer, sg[i], wave, n_src);
    }
    for (int e = 0; e < 6; ++e) {
      const int i = kLocalEdgeVertices[e][0], j = kLocalEdgeVertices[e][1];
      if (sg[i] == sg[j] || ec[e] != kNone) continue;
      const Vec3 normal = plane_mode || fixed_normal_ ? n_src
                                     : closest_axis(interpolate_frames(field_.rotations[v[i].index()],
                                                                       field_.rotations[v[j].index()], 0.5),
                                                    n_src);
      make_cut(i, j, layer_->cut_parameter(v[i], v[j]), normal, src);
    }
  }
  // Face propagation: faces holding a positioned cut decide their third vertex or position their
  // second cut, until nothing changes (at most 6 cuts: bounded).
  for (int pass = 0; pass < 8 && !layer_; ++pass) {
    bool changed = false;
    for (int f = 0; f < 4; ++f) {
      const auto& fv = kLocalFaceVertices[f];
      for (int k = 0; k < 3; ++k) {
        const int a = fv[k], b = fv[(k + 1) % 3], c = fv[(k + 2) % 3];
        const std::uint32_t from = ec[kLocalEdgeOf[a][b]];
        if (from == kNone) continue;
        const bool decide = sg[c] == 0;
        int target = -1;  // vertex joined with c by the pending cut edge
        if (!decide) {
          if (sg[a] != sg[c] && ec[kLocalEdgeOf[a][c]] == kNone) target = a;
          else if (sg[b] != sg[c] && ec[kLocalEdgeOf[b][c]] == kNone) target = b;
          else continue;
        }
        const double len = std::max({edge_len(a, b), edge_len(a, c), edge_len(b, c)});
        const Vec3& pn = cuts_[from].normal;
        const Vec3& pp = cuts_[from].point;
        int exit_vertex = -1;  // a or b: the cut goes on (exit_vertex, c)
        double tau = 0.5;      // from exit_vertex to c
        Vec3 normal = plane_mode ? n_src : pn;
        bool traced = false;
        // A cut through a vertex (within vertex_snap: clamped there, or moved there because a trace
        // left through the other edge) is a symbolic position, not a geometric one: the sheet may
        // pass that vertex on the other side than the vertex sides say. A trace started there only
        // sees the direction of the sheet at the corner, so the edge it leaves through would give c
        // the side of a or b whatever the distance of c to the sheet, and a vertex an edge length off
        // the sheet could go to the wrong side (the sheet then drifts away from the field and folds).
        // From such a cut, c's side and the cut position follow the local plane instead.
        const double s_from = param_from(from, a);
        const bool from_vertex = s_from <= snap_ || s_from >= 1 - snap_;
        if (!plane_mode && !from_vertex) {
          const FaceTrace ft = trace_face({x[a], x[b], x[c]}, {q[a], q[b], q[c]}, s_from, pn,
                                          opt_.face_step, opt_.max_face_steps);
          ++traces_;
          steps_ += static_cast<std::size_t>(ft.steps);
          if (!ft.ok) ++fallbacks_;
          if (ft.ok) {
            traced = true;
            normal = ft.normal;
            exit_vertex = ft.exit == 0 ? a : b;
            tau = ft.tau;
          }
        }
        if (decide) {
          if (traced) {
            if (tau >= 1 - snap_) {
              // Through c: c lies on zero_side_; the cut joins c to the vertex of the other side.
              ++snapped_;
              sg[c] = zero_side_;
              const int other = sg[a] != sg[c] ? a : b;
              if (other != exit_vertex) tau = 1;
              exit_vertex = other;
            } else {
              sg[c] = -sg[exit_vertex];
            }
          } else {
            const Vec3& plane_p = plane_mode ? p_src : pp;
            const Vec3& plane_n = plane_mode ? n_src : pn;
            sg[c] = plane_side(plane_p, plane_n, c, len);
            exit_vertex = sg[a] != sg[c] ? a : b;
            tau = plane_tau(plane_p, plane_n, exit_vertex, c);
          }
          set_side(v[c], layer, sg[c], wave, normal);
        } else {
          if (traced) {
            if (exit_vertex != target) {
              // The trace left through the other edge: the sheet passes next to c.
              tau = 1;
              exit_vertex = target;
              ++snapped_;
            }
          } else {
            const Vec3& plane_p = plane_mode ? p_src : pp;
            const Vec3& plane_n = plane_mode ? n_src : pn;
            exit_vertex = target;
            tau = plane_tau(plane_p, plane_n, target, c);
          }
        }
        make_cut(exit_vertex, c, tau, normal, from);
        changed = true;
      }
    }
    if (!changed) break;
  }

  Piece piece;
  piece.tet = t, piece.layer = layer, piece.wave = wave;
  Vec3 sum{};
  for (int e = 0; e < 6; ++e) {
    if (ec[e] == kNone) continue;
    if (piece.num_cuts < 4) piece.cuts[piece.num_cuts++] = ec[e];
    const Vec3& n = cuts_[ec[e]].normal;
    sum = sum + (dot(n, n_src) < 0 ? -1.0 * n : n);
  }
  for (int i = 0; i < 4; ++i) piece.signs |= static_cast<std::uint8_t>((sg[i] > 0) << i);
  piece.normal = plane_mode ? n_src : (norm(sum) > 0 ? normalized(sum) : n_src);
  piece.geometric = geometric_normal(t, piece.signs, ec);
  // Geometric filter (section 3.2): the sheet may not turn by more than acos(lambda_g) from the
  // piece its front came from; the new cuts of a piece that turns more stay in the sheet but do not
  // propagate.
  if (opt_.geometric_filter > -1 && !created.empty()) {
    const std::uint32_t from = cuts_[src].creator;
    if (from != kNone && !layer_) {  // a boundary sheet's shape is the layer's: not filtered
      const Vec3& g0 = pieces_[from].geometric;
      const Vec3& g1 = piece.geometric;
      if (norm(g0) > 0 && norm(g1) > 0 && dot(g0, g1) <= opt_.geometric_filter) {
        for (std::uint32_t c : created) cuts_[c].front = false;
        filtered_ += created.size();
      }
    }
  }
  std::uint32_t count = 0;
  std::uint32_t* link = &tet_head_[t.index()];
  while (*link != kNone) link = &pieces_[*link].next, ++count;
  piece.index_in_tet = count;
  *link = static_cast<std::uint32_t>(pieces_.size());
  pieces_.push_back(piece);
  for (std::uint32_t c : created) queue_from(c, t);
}

void Engine::check_closure() {
  // A cut edge whose tets do not all hold the sheet, and were not stopped, leads to tets that no
  // front reached (their fronts were all dropped by the geometric filter).
  const std::size_t n = cuts_.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (cuts_[i].alias_of != kNone) continue;
    for (TetId t : mesh_.edge_tets(cuts_[i].edge)) {
      if (tet_head_[t.index()] != kNone || (tet_flags_[t.index()] & kStopped)) continue;
      add_stop(SheetStop::Reason::filtered, t, kNone,
               fmt::format("the geometric filter kept the sheet from reaching tet {} {}: it would turn back sharply "
                           "there (the field turns within about an edge); a finer mesh or a pick farther away may let "
                           "it through", t.value,
                           fmt_point(mesh_.tet_centroid(t))));
    }
  }
}

DualSheet Engine::run(const StartSpec& start) {
  fixed_normal_ = start.kind == SheetKind::plane;
  cut_first_tet(start);
  std::uint32_t wave = 1;
  std::vector<Candidate> current;
  while (!next_.empty()) {
    if (wave > opt_.max_waves) {
      // Every tet still waiting is where a front stopped (one stop, counting them).
      std::sort(next_.begin(), next_.end(), [](const Candidate& a, const Candidate& b) { return a.tet < b.tet; });
      const TetId first(next_.front().tet);
      const std::string message = fmt::format("stopped after {} waves (max_waves), first at tet {} {}", opt_.max_waves,
                                              first.value, fmt_point(mesh_.tet_centroid(first)));
      for (const Candidate& c : next_)
        if (!(tet_flags_[c.tet] & kStopped) && !has_piece(TetId(c.tet), c.layer)) add_stop(SheetStop::Reason::wave_limit, TetId(c.tet), kNone, message);
      next_.clear();
      break;
    }
    current.swap(next_);
    next_.clear();
    // Deterministic order: by tet, then layer, the lowest cut id as the incoming front.
    std::sort(current.begin(), current.end(), [](const Candidate& a, const Candidate& b) {
      return a.tet != b.tet ? a.tet < b.tet : a.layer != b.layer ? a.layer < b.layer : a.cut < b.cut;
    });
    current.erase(std::unique(current.begin(), current.end(),
                              [](const Candidate& a, const Candidate& b) { return a.tet == b.tet && a.layer == b.layer; }),
                  current.end());
    for (const Candidate& c : current) process(c, wave);
    ++wave;
    if (opt_.end_at_first_stop && stopped_ && !next_.empty()) {
      partial_ = true;
      next_.clear();
    }
  }
  waves_ = wave;
  if (!partial_) check_closure();
  return output(start);
}

DualSheet Engine::output(const StartSpec& start) {
  DualSheet sheet;
  sheet.kind = start.kind;
  sheet.start_tet = start.tet;
  sheet.start_point = start.point;
  sheet.start_normal = start_normal_;
  sheet.start_direction = start_direction_;
  sheet.start_angle_deg = start_angle_;
  sheet.start_next_angle_deg = start_next_angle_;
  sheet.start_axes = start_axes_;
  sheet.warnings = std::move(warnings_);
  sheet.waves = waves_;
  sheet.partial = partial_;
  sheet.layers = num_layers_;
  sheet.filtered_cuts = filtered_;
  sheet.snapped_cuts = snapped_;
  sheet.face_traces = traces_;
  sheet.trace_steps = steps_;
  sheet.trace_fallbacks = fallbacks_;
  // Cuts sorted by (edge, creation order); aliases map to their original.
  // Sorted as packed (key << 32 | index) integers: no indirection in the comparisons.
  std::vector<std::uint64_t> keys;
  keys.reserve(cuts_.size());
  for (std::uint32_t i = 0; i < cuts_.size(); ++i)
    if (cuts_[i].alias_of == kNone) keys.push_back(std::uint64_t{cuts_[i].edge.value} << 32 | i);
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> order(keys.size());
  for (std::size_t k = 0; k < keys.size(); ++k) order[k] = static_cast<std::uint32_t>(keys[k]);
  std::vector<std::uint32_t> out_index(cuts_.size(), kNone);
  sheet.cuts.reserve(order.size());
  for (std::uint32_t k = 0; k < order.size(); ++k) {
    const Cut& c = cuts_[order[k]];
    out_index[order[k]] = k;
    const std::uint32_t piece = (!sheet.cuts.empty() && sheet.cuts.back().edge == c.edge) ? sheet.cuts.back().piece + 1 : 0;
    sheet.cuts.push_back({c.edge, piece, c.t, c.point, c.normal, c.layer, c.wave});
  }
  for (std::uint32_t i = 0; i < cuts_.size(); ++i)
    if (cuts_[i].alias_of != kNone) out_index[i] = out_index[cuts_[i].alias_of];
  // (tet, index in tet) is unique: a tet's pieces are numbered 0, 1, ... in creation order.
  keys.clear();
  for (std::uint32_t i = 0; i < pieces_.size(); ++i) keys.push_back(std::uint64_t{pieces_[i].tet.value} << 32 | i);
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> porder(keys.size());
  for (std::size_t k = 0; k < keys.size(); ++k) porder[k] = static_cast<std::uint32_t>(keys[k]);
  std::vector<std::uint8_t> signs;
  signs.reserve(porder.size());
  sheet.pieces.reserve(porder.size());
  for (std::uint32_t i : porder) {
    const Piece& p = pieces_[i];
    SheetTetPiece out;
    out.tet = p.tet, out.piece = p.index_in_tet, out.normal = p.normal, out.wave = p.wave, out.layer = p.layer;
    out.num_cuts = p.num_cuts;
    for (int k = 0; k < p.num_cuts; ++k) out.cuts[k] = out_index[p.cuts[k]];
    if (out.piece == 1) ++sheet.self_intersections;
    sheet.pieces.push_back(out);
    signs.push_back(p.signs);
  }
  std::sort(stops_.begin(), stops_.end(), [](const SheetStop& a, const SheetStop& b) {
    return a.reason != b.reason ? a.reason < b.reason : a.singular_entity < b.singular_entity;
  });
  sheet.stops = std::move(stops_);
  sheet.status = SheetStatus::closed;
  for (const SheetStop& s : sheet.stops)
    if (s.reason != SheetStop::Reason::boundary_layer_end) sheet.status = SheetStatus::stopped;
  build_display_surface(mesh_, signs, sheet);
  return sheet;
}

}  // namespace

Status check_trace_inputs(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                          TetId start, const Vec3& direction) {
  if (field.rotations.size() != mesh.num_vertices())
    return Error{ErrorKind::internal, fmt::format("frame field has {} frames for {} vertices", field.rotations.size(),
                                                  mesh.num_vertices())};
  if (singularities.tet_class.size() != mesh.num_tets() || singularities.tet_line.size() != mesh.num_tets() ||
      singularities.tet_point.size() != mesh.num_tets())
    return Error{ErrorKind::internal, fmt::format("singularity graph does not match the mesh ({} tets)", mesh.num_tets())};
  if (!start.valid() || start.index() >= mesh.num_tets())
    return input_error(fmt::format("tet {} does not exist (the mesh has {} tets)",
                                   start.valid() ? static_cast<long>(start.value) : -1L, mesh.num_tets()));
  const double dn = norm(direction);
  if (!(dn > 0) || !std::isfinite(dn))
    return input_error(fmt::format("sheet direction {} is not a nonzero finite vector", fmt_point(direction)));
  if (singularities.tet_class[start.index()] != TetSingularity::regular) {
    const TetId r = nearest_regular_tet(mesh, singularities, start);
    const char* what = singularities.tet_class[start.index()] == TetSingularity::point ? "a singular point" : "a singular line";
    if (!r.valid())
      return input_error(fmt::format("tet {} holds {}: the frame cannot be interpolated there, and no regular tet "
                                     "is reachable from it",
                                     start.value, what));
    return input_error(fmt::format("tet {} holds {}: the frame cannot be interpolated there; pick a regular tet, "
                                   "e.g. the nearest one, tet {} at {}",
                                   start.value, what, r.value, fmt_point(mesh.tet_centroid(r))));
  }
  return Ok{};
}

DualSheet run_trace(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                    const SheetOptions& options, const StartSpec& start) {
  const auto t0 = std::chrono::steady_clock::now();
  Engine engine(mesh, field, singularities, options, start.layer);
  DualSheet sheet = engine.run(start);
  sheet.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sheet;
}

}  // namespace sheet_detail

Expected<DualSheet> trace_sheet(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                                TetId start, const Vec3& direction, const SheetOptions& options) {
  if (Status s = sheet_detail::check_trace_inputs(mesh, field, singularities, start, direction); !s) return s.error();
  sheet_detail::StartSpec spec;
  spec.tet = start;
  spec.point = mesh.tet_centroid(start);
  spec.at_centre = true;
  spec.direction = direction;
  return sheet_detail::run_trace(mesh, field, singularities, options, spec);
}

Expected<DualSheet> trace_sheet(const TetMesh& mesh, const FrameField& field, const SingularityGraph& singularities,
                                const TetLocator& locator, const Vec3& point, const Vec3& direction,
                                const SheetOptions& options) {
  const Expected<TetId> located = sheet_detail::locate_pick(locator, point);
  if (!located) return located.error();
  const TetId start = *located;
  if (Status s = sheet_detail::check_trace_inputs(mesh, field, singularities, start, direction); !s) return s.error();
  sheet_detail::StartSpec spec;
  spec.tet = start;
  spec.point = point;
  spec.at_centre = false;
  spec.direction = direction;
  return sheet_detail::run_trace(mesh, field, singularities, options, spec);
}

}  // namespace dualblock
