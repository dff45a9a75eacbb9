#include "dualblock/singularity/singularity_graph.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "dualblock/frame/frame_math.h"

namespace dualblock {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;

// Multiplication table of the cube group (indices into cube_group(), identity = 0).
struct CubeTables {
  std::array<std::array<std::uint8_t, 24>, 24> mul{};  // mul[i][j]: g_i * g_j
  std::array<std::uint8_t, 24> inv{};
  std::array<double, 24> angle_deg{};                  // 0, 90, 120 or 180 (exact)
};

int nearest_cube_element(const Eigen::Quaterniond& q) {
  const auto& group = cube_group();
  int best = 0;
  double best_dot = -1;
  for (int i = 0; i < 24; ++i) {
    const double d = std::abs(q.coeffs().dot(group[i].coeffs()));
    if (d > best_dot) {
      best_dot = d;
      best = i;
    }
  }
  return best;
}

CubeTables build_cube_tables() {
  const auto& group = cube_group();
  CubeTables t;
  for (int i = 0; i < 24; ++i) {
    for (int j = 0; j < 24; ++j) t.mul[i][j] = static_cast<std::uint8_t>(nearest_cube_element(group[i] * group[j]));
    t.inv[i] = static_cast<std::uint8_t>(nearest_cube_element(group[i].conjugate()));
    const double w = std::min(1.0, std::abs(group[i].w()));
    t.angle_deg[i] = std::round(2 * std::acos(w) * kRadToDeg);
  }
  return t;
}

// An immutable table, built once (thread-safe static initialisation).
const CubeTables& make_cube_tables() {
  static const CubeTables tables = build_cube_tables();
  return tables;
}

// log of a unit quaternion: the rotation vector (angle in [0, pi] times the unit axis).
Eigen::Vector3d rotation_vector(Eigen::Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-300) return Eigen::Vector3d::Zero();
  return q.vec() * (2 * std::atan2(s, q.w()) / s);
}

Eigen::Vector3d to_eigen(const Vec3& v) { return {v[0], v[1], v[2]}; }
Vec3 to_vec3(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

SH9 sh_of_vertex(const FrameField& field, std::size_t v) {
  if (field.sh.size() == field.rotations.size()) return field.sh[v];
  return sh_of_rotation(field.rotations[v].toRotationMatrix());
}

struct EdgeTransport {
  int element = 0;                                    // R_u transported to v is R_v * g_element
  Eigen::Vector3d turn = Eigen::Vector3d::Zero();     // sum of the world rotation vectors of the steps
};

// Carries the frame of u to v (see the header). Deterministic for a given (u, v).
EdgeTransport transport_edge(const FrameField& field, std::size_t u, std::size_t v, const SingularityOptions& options,
                             bool with_turn) {
  const Eigen::Quaterniond& ru = field.rotations[u];
  const Eigen::Quaterniond& rv = field.rotations[v];
  const Match direct = closest_image(ru, rv);
  int steps = 1;
  const double angle = direct.angle * kRadToDeg;
  if (angle > options.subdivide_angle_deg && options.max_edge_steps >= 2) {
    const double step = options.edge_step_deg > 0 ? options.edge_step_deg : 15.0;
    steps = std::clamp(static_cast<int>(std::ceil(angle / step)), 2, options.max_edge_steps);
  }
  EdgeTransport out;
  Eigen::Quaterniond image = direct.image;
  if (steps == 1) {
    if (with_turn) out.turn = rotation_vector(direct.image * ru.conjugate());
  } else {
    const SH9 qu = sh_of_vertex(field, u), qv = sh_of_vertex(field, v);
    image = ru;
    for (int i = 1; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      const Eigen::Quaterniond target = i == steps ? rv : project_to_frame((1 - t) * qu + t * qv, &image).rotation;
      const Match m = closest_image(image, target);
      if (with_turn) out.turn += rotation_vector(m.image * image.conjugate());
      image = m.image;
    }
  }
  out.element = nearest_cube_element(rv.conjugate() * image);
  return out;
}

constexpr int local_edge(int a, int b) {
  for (int j = 0; j < 6; ++j)
    if ((kLocalEdgeVertices[j][0] == a && kLocalEdgeVertices[j][1] == b) ||
        (kLocalEdgeVertices[j][0] == b && kLocalEdgeVertices[j][1] == a))
      return j;
  return -1;
}

// G = g_ca g_bc g_ab from the per-edge transitions (stored from the lower vertex id).
int face_element(const TetMesh& mesh, const std::vector<std::uint8_t>& edge_element, const CubeTables& cube, TetId t,
                 int f) {
  const auto& lf = kLocalFaceVertices[f];
  int g = 0;
  for (int k = 0; k < 3; ++k) {
    const int la = lf[k], lb = lf[(k + 1) % 3];
    const EdgeId e = mesh.tet_edge(t, local_edge(la, lb));
    int ge = edge_element[e.index()];
    if (mesh.tet_vertex(t, la).value > mesh.tet_vertex(t, lb).value) ge = cube.inv[ge];
    g = cube.mul[ge][g];
  }
  return g;
}

int face_valence(double angle_deg, double axis_dot_normal, double turning_deg) {
  if (angle_deg < 1) return 4;
  if (std::abs(angle_deg - 90) < 1) {
    const double s = axis_dot_normal != 0 ? axis_dot_normal : turning_deg;
    return s > 0 ? 3 : 5;
  }
  if (std::abs(angle_deg - 180) < 1) return turning_deg >= 0 ? 2 : 6;
  return 0;
}

// `turn_out`, when given, receives the accumulated rotation vector of the loop (world, radians).
FaceHolonomy face_holonomy_impl(const TetMesh& mesh, const FrameField& field, const CubeTables& cube, TetId t, int f,
                                const SingularityOptions& options, Eigen::Vector3d* turn_out = nullptr) {
  const auto fv = mesh.tet_face_vertices(t, f);
  int g = 0;
  Eigen::Vector3d turn = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const VertexId x = fv[k], y = fv[(k + 1) % 3];
    const bool forward = x.value < y.value;
    const EdgeTransport tr = forward ? transport_edge(field, x.index(), y.index(), options, true)
                                     : transport_edge(field, y.index(), x.index(), options, true);
    const int ge = forward ? tr.element : cube.inv[tr.element];
    turn += forward ? tr.turn : Eigen::Vector3d(-tr.turn);
    g = cube.mul[ge][g];
  }
  FaceHolonomy h;
  h.element = g;
  h.angle_deg = cube.angle_deg[g];
  const Vec3 n = cross(mesh.point(fv[1]) - mesh.point(fv[0]), mesh.point(fv[2]) - mesh.point(fv[0]));
  h.normal = normalized(n);
  const Eigen::Vector3d normal = to_eigen(h.normal);
  Eigen::Vector3d along = normal;
  double axis_dot_normal = 0;
  if (g != 0) {
    const Eigen::Quaterniond& ra = field.rotations[fv[0].index()];
    Eigen::Quaterniond w = ra * cube_group()[g] * ra.conjugate();
    if (w.w() < 0) w.coeffs() = -w.coeffs();
    const Eigen::Vector3d axis = w.vec().normalized();
    h.axis = to_vec3(axis);
    axis_dot_normal = axis.dot(normal);
    along = axis_dot_normal >= 0 ? axis : Eigen::Vector3d(-axis);
  }
  h.turning_deg = turn.dot(along) * kRadToDeg;
  h.valence = face_valence(h.angle_deg, axis_dot_normal, h.turning_deg);
  if (turn_out) *turn_out = turn;
  return h;
}

struct ChainFace {
  TetId tet;
  int local = 0;
  double sign = 1;  // the normal pointing along the chain is sign * (outward normal of (tet, local))
  int before = -1;  // index in the chain of the tet before the face (-1: the face precedes the first tet)
};

// A line's tets and the singular faces it crosses, in chain order.
struct Chain {
  std::vector<TetId> tets;
  std::vector<ChainFace> faces;
};

// Phase 1: one transition (cube group element) per edge.
std::vector<std::uint8_t> edge_transitions(const TetMesh& mesh, const FrameField& field, const SingularityOptions& options) {
  std::vector<std::uint8_t> edge_element(mesh.num_edges());
  for (std::size_t e = 0; e < edge_element.size(); ++e) {
    const auto ev = mesh.edge_vertices(EdgeId(static_cast<std::uint32_t>(e)));
    edge_element[e] = static_cast<std::uint8_t>(transport_edge(field, ev[0].index(), ev[1].index(), options, false).element);
  }
  return edge_element;
}

// Phase 2: face holonomies, each interior face once from its lower tet, then copied to the other side.
void mark_singular_faces(const TetMesh& mesh, const std::vector<std::uint8_t>& edge_element, const CubeTables& cube,
                         const SingularityOptions& options, SingularityGraph& graph) {
  const std::size_t nt = mesh.num_tets();
  graph.singular_faces.assign(nt, 0);
  for (std::size_t i = 0; i < nt; ++i) {
    const TetId t(static_cast<std::uint32_t>(i));
    for (int f = 0; f < 4; ++f) {
      const TetId nb = mesh.tet_neighbour(t, f);
      if (nb.valid() && nb < t) continue;
      const int g = face_element(mesh, edge_element, cube, t, f);
      if (cube.angle_deg[g] > options.holonomy_angle_deg) graph.singular_faces[i] |= static_cast<std::uint8_t>(1u << f);
    }
  }
  for (std::size_t i = 0; i < nt; ++i) {
    const TetId t(static_cast<std::uint32_t>(i));
    for (int f = 0; f < 4; ++f) {
      const TetId nb = mesh.tet_neighbour(t, f);
      if (!nb.valid() || !(nb < t)) continue;
      if (graph.singular_faces[nb.index()] & (1u << mesh.tet_neighbour_face(t, f)))
        graph.singular_faces[i] |= static_cast<std::uint8_t>(1u << f);
    }
  }
}

// Phase 3: tet classes by the number of singular faces (interior and boundary together).
void classify_tets(const TetMesh& mesh, SingularityGraph& graph) {
  const std::size_t nt = mesh.num_tets();
  graph.tet_class.assign(nt, TetSingularity::regular);
  for (std::size_t i = 0; i < nt; ++i) {
    const std::uint8_t bits = graph.singular_faces[i];
    if (!bits) continue;
    const TetId t(static_cast<std::uint32_t>(i));
    int interior = 0, boundary = 0;
    for (int f = 0; f < 4; ++f)
      if (bits & (1u << f)) (mesh.tet_neighbour(t, f).valid() ? interior : boundary)++;
    TetSingularity c = TetSingularity::point;
    if (interior + boundary == 2) c = boundary == 0 ? TetSingularity::line : TetSingularity::line_end;
    else if (interior + boundary == 1) c = TetSingularity::line_end;
    graph.tet_class[i] = c;
  }
}

// Phase 4: points, face-adjacent point tets merged, in increasing tet id.
void collect_points(const TetMesh& mesh, SingularityGraph& graph) {
  const std::size_t nt = mesh.num_tets();
  graph.tet_point.assign(nt, kInvalidIndex);
  for (std::size_t i = 0; i < nt; ++i) {
    if (graph.tet_class[i] != TetSingularity::point || graph.tet_point[i] != kInvalidIndex) continue;
    const std::uint32_t index = static_cast<std::uint32_t>(graph.points.size());
    SingularPoint point;
    std::vector<TetId> stack = {TetId(static_cast<std::uint32_t>(i))};
    graph.tet_point[i] = index;
    while (!stack.empty()) {
      const TetId t = stack.back();
      stack.pop_back();
      point.tets.push_back(t);
      for (int f = 0; f < 4; ++f) {
        const TetId nb = mesh.tet_neighbour(t, f);
        if (!nb.valid()) {
          point.boundary = true;
          continue;
        }
        if (graph.tet_class[nb.index()] == TetSingularity::point && graph.tet_point[nb.index()] == kInvalidIndex) {
          graph.tet_point[nb.index()] = index;
          stack.push_back(nb);
        }
      }
    }
    std::sort(point.tets.begin(), point.tets.end());
    Vec3 sum{};
    for (TetId t : point.tets) sum = sum + mesh.tet_centroid(t);
    point.position = (1.0 / static_cast<double>(point.tets.size())) * sum;
    graph.points.push_back(std::move(point));
  }
}

// Phase 5: lines, chains of line / line_end tets through their singular faces: from line ends
// first, then from points, then the loops left.
class LineTracer {
 public:
  LineTracer(const TetMesh& mesh, SingularityGraph& graph) : mesh_(mesh), graph_(graph) {}

  std::vector<Chain> trace() {
    graph_.tet_line.assign(mesh_.num_tets(), kInvalidIndex);
    from_line_ends();
    from_points();
    loops();
    return std::move(chains_);
  }

 private:
  TetSingularity cls(TetId t) const { return graph_.tet_class[t.index()]; }
  bool line_like(TetId t) const { return cls(t) == TetSingularity::line || cls(t) == TetSingularity::line_end; }
  int other_face(TetId t, int entered) const {
    for (int f = 0; f < 4; ++f)
      if (f != entered && (graph_.singular_faces[t.index()] & (1u << f))) return f;
    return -1;
  }
  LineEnd point_end(TetId p) const {
    LineEnd end;
    end.kind = LineEnd::Kind::point;
    end.point = graph_.tet_point[p.index()];
    end.position = graph_.points[end.point].position;
    return end;
  }
  LineEnd boundary_end(TetId t, int f) const {
    LineEnd end;
    end.kind = LineEnd::Kind::boundary;
    const auto fv = mesh_.tet_face_vertices(t, f);
    end.position = (1.0 / 3.0) * (mesh_.point(fv[0]) + mesh_.point(fv[1]) + mesh_.point(fv[2]));
    return end;
  }
  LineEnd open_end(TetId t) const {
    LineEnd end;
    end.kind = LineEnd::Kind::open;
    end.position = mesh_.tet_centroid(t);
    return end;
  }

  // Appends `first` (entered through its local face `entered`, -1 for none) and what follows.
  LineEnd follow(Chain& chain, TetId first, int entered, TetId loop_start, std::uint32_t line) {
    TetId cur = first;
    int in = entered;
    for (;;) {
      chain.tets.push_back(cur);
      graph_.tet_line[cur.index()] = line;
      const int out = other_face(cur, in);
      if (out < 0) return open_end(cur);
      chain.faces.push_back({cur, out, 1, static_cast<int>(chain.tets.size()) - 1});
      const TetId nb = mesh_.tet_neighbour(cur, out);
      if (!nb.valid()) return boundary_end(cur, out);
      if (cls(nb) == TetSingularity::point) return point_end(nb);
      if (nb == loop_start) {
        LineEnd end;
        end.kind = LineEnd::Kind::loop;
        end.position = mesh_.tet_centroid(loop_start);
        return end;
      }
      if (!line_like(nb) || graph_.tet_line[nb.index()] != kInvalidIndex) return open_end(cur);  // broken invariant guard
      in = mesh_.tet_neighbour_face(cur, out);
      cur = nb;
    }
  }

  void add_line(Chain&& chain, const LineEnd& e0, const LineEnd& e1) {
    SingularLine line;
    line.ends = {e0, e1};
    line.tets = std::move(chain.tets);
    graph_.lines.push_back(std::move(line));
    chains_.push_back(std::move(chain));
  }

  // From line ends (a boundary face first, so the chain runs inwards).
  void from_line_ends() {
    for (std::size_t i = 0; i < mesh_.num_tets(); ++i) {
      const TetId t(static_cast<std::uint32_t>(i));
      if (cls(t) != TetSingularity::line_end || graph_.tet_line[i] != kInvalidIndex) continue;
      const std::uint32_t index = static_cast<std::uint32_t>(graph_.lines.size());
      Chain chain;
      int start = -1;
      for (int f = 0; f < 4 && start < 0; ++f)
        if ((graph_.singular_faces[i] & (1u << f)) && !mesh_.tet_neighbour(t, f).valid()) start = f;
      LineEnd e0 = open_end(t);
      if (start >= 0) {
        e0 = boundary_end(t, start);
        chain.faces.push_back({t, start, -1, -1});
      }
      const LineEnd e1 = follow(chain, t, start, TetId::invalid(), index);
      add_line(std::move(chain), e0, e1);
    }
  }

  void from_points() {
    for (std::size_t i = 0; i < mesh_.num_tets(); ++i) {
      const TetId p(static_cast<std::uint32_t>(i));
      if (cls(p) != TetSingularity::point) continue;
      for (int f = 0; f < 4; ++f) {
        if (!(graph_.singular_faces[i] & (1u << f))) continue;
        const TetId nb = mesh_.tet_neighbour(p, f);
        if (!nb.valid() || !line_like(nb) || graph_.tet_line[nb.index()] != kInvalidIndex) continue;
        const std::uint32_t index = static_cast<std::uint32_t>(graph_.lines.size());
        Chain chain;
        chain.faces.push_back({p, f, 1, -1});
        const LineEnd e1 = follow(chain, nb, mesh_.tet_neighbour_face(p, f), TetId::invalid(), index);
        add_line(std::move(chain), point_end(p), e1);
      }
    }
  }

  void loops() {
    for (std::size_t i = 0; i < mesh_.num_tets(); ++i) {
      const TetId t(static_cast<std::uint32_t>(i));
      if (!line_like(t) || graph_.tet_line[i] != kInvalidIndex) continue;
      const std::uint32_t index = static_cast<std::uint32_t>(graph_.lines.size());
      Chain chain;
      const LineEnd e1 = follow(chain, t, -1, t, index);
      const LineEnd e0 = e1.kind == LineEnd::Kind::loop ? e1 : open_end(t);
      add_line(std::move(chain), e0, e1);
    }
  }

  const TetMesh& mesh_;
  SingularityGraph& graph_;
  std::vector<Chain> chains_;
};

// Label counts and longest runs of consecutive 3 (resp. 5) labels.
struct Tally {
  std::array<int, 7> count{};
  int run_label = -1, run = 0, longest3 = 0, longest5 = 0;
  void add(int label) {
    count[label]++;
    run = label == run_label ? run + 1 : 1;
    run_label = label;
    if (label == 3) longest3 = std::max(longest3, run);
    if (label == 5) longest5 = std::max(longest5, run);
  }
};

// Phase 6: a line's length, direction and valence from the faces of its chain.
// Labels are read against the local tangent of the chain (a window of tets around the face), not
// the face normal: the chain of tets zigzags, and a face it crosses sideways has a normal nearly
// orthogonal to the line, which would make the sign of a.n noise.
void describe_line(const TetMesh& mesh, const FrameField& field, const CubeTables& cube, const SingularityOptions& options,
                   const Chain& chain, SingularLine& line) {
  Vec3 prev = line.ends[0].position;
  for (TetId t : line.tets) {
    const Vec3 c = mesh.tet_centroid(t);
    line.length += norm(c - prev);
    prev = c;
  }
  line.length += norm(line.ends[1].position - prev);

  const bool loop = line.ends[0].kind == LineEnd::Kind::loop;
  std::vector<Vec3> polyline;  // non-loop: ends[0], centroids, ends[1]; loop: the centroids
  if (!loop) polyline.push_back(line.ends[0].position);
  for (TetId t : line.tets) polyline.push_back(mesh.tet_centroid(t));
  if (!loop) polyline.push_back(line.ends[1].position);
  const int np = static_cast<int>(polyline.size());
  const int window = std::max(0, options.tangent_window);
  const auto tangent = [&](int segment) {  // the face lies on polyline[segment] -> polyline[segment + 1]
    Vec3 d{};
    if (loop) {
      const int w = std::min(window, (np - 1) / 2);
      d = polyline[((segment + 1 + w) % np + np) % np] - polyline[((segment - w) % np + np) % np];
    } else {
      d = polyline[std::min(segment + 1 + window, np - 1)] - polyline[std::max(segment - window, 0)];
    }
    return to_eigen(normalized(d));
  };

  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), first = Eigen::Vector3d::Zero();
  // Over the determined faces and over all faces (the fallback when none is determined).
  Tally determined, all;
  for (const ChainFace& cf : chain.faces) {
    TetId owner = cf.tet;
    int local = cf.local;
    const TetId nb = mesh.tet_neighbour(cf.tet, cf.local);
    if (nb.valid() && nb < cf.tet) {
      owner = nb;
      local = mesh.tet_neighbour_face(cf.tet, cf.local);
    }
    Eigen::Vector3d turn;
    const FaceHolonomy h = face_holonomy_impl(mesh, field, cube, owner, local, options, &turn);
    // With the loop oriented along the chain: W = +angle about axis_chain, turn_chain.
    const double orientation = owner == cf.tet ? cf.sign : -cf.sign;
    const Eigen::Vector3d axis_chain = orientation * to_eigen(h.axis);
    const Eigen::Vector3d turn_chain = orientation * turn;
    const int segment = loop ? cf.before : cf.before + 1;
    Eigen::Vector3d t = tangent(segment);
    if (t.squaredNorm() == 0) t = orientation * to_eigen(h.normal);
    const double cosine = axis_chain.dot(t);
    const Eigen::Vector3d along = cosine >= 0 ? axis_chain : Eigen::Vector3d(-axis_chain);
    sum += along;
    if (first.squaredNorm() == 0) first = along;
    int label = 0;
    if (std::abs(h.angle_deg - 90) < 1) label = cosine > 0 ? 3 : 5;
    else if (std::abs(h.angle_deg - 180) < 1) label = turn_chain.dot(along) >= 0 ? 2 : 6;
    all.add(label);
    // Near a boundary end the chain often hooks into the surface (at a concave edge): its
    // tangent there says little about the line.
    const int nseg = np - 1;
    const bool near_boundary_end = (line.ends[0].kind == LineEnd::Kind::boundary && segment <= window) ||
                                   (line.ends[1].kind == LineEnd::Kind::boundary && segment >= nseg - 1 - window);
    if (std::abs(cosine) >= options.label_min_cos && !near_boundary_end) determined.add(label);
  }
  const Tally& tally = determined.run > 0 ? determined : all;
  const std::array<int, 7>& count = tally.count;
  line.direction = to_vec3(sum.norm() > 1e-9 ? sum.normalized() : first);
  int best = 0;
  for (int v : {2, 3, 5, 6})
    if (count[v] > count[best]) best = v;
  line.valence = best;
  const int min_run = std::max(1, options.min_label_run);
  line.mixed_3_5 = tally.longest3 >= min_run && tally.longest5 >= min_run;
}

}  // namespace

std::size_t SingularityGraph::singular_tets() const {
  return static_cast<std::size_t>(
      std::count_if(tet_class.begin(), tet_class.end(), [](TetSingularity c) { return c != TetSingularity::regular; }));
}
std::size_t SingularityGraph::interior_points() const {
  return static_cast<std::size_t>(std::count_if(points.begin(), points.end(), [](const SingularPoint& p) { return !p.boundary; }));
}
std::size_t SingularityGraph::boundary_points() const { return points.size() - interior_points(); }
std::size_t SingularityGraph::mixed_lines() const {
  return static_cast<std::size_t>(std::count_if(lines.begin(), lines.end(), [](const SingularLine& l) { return l.mixed_3_5; }));
}

FaceHolonomy face_holonomy(const TetMesh& mesh, const FrameField& field, TetId tet, int local_face,
                           const SingularityOptions& options) {
  assert(field.size() == mesh.num_vertices());
  return face_holonomy_impl(mesh, field, make_cube_tables(), tet, local_face, options);
}

SingularityGraph detect_singularities(const TetMesh& mesh, const FrameField& field, const SingularityOptions& options) {
  assert(field.size() == mesh.num_vertices());
  const CubeTables& cube = make_cube_tables();
  SingularityGraph graph;
  mark_singular_faces(mesh, edge_transitions(mesh, field, options), cube, options, graph);
  classify_tets(mesh, graph);
  collect_points(mesh, graph);
  const std::vector<Chain> chains = LineTracer(mesh, graph).trace();
  for (std::uint32_t li = 0; li < graph.lines.size(); ++li) {
    SingularLine& line = graph.lines[li];
    for (const LineEnd& end : line.ends)
      if (end.kind == LineEnd::Kind::point) graph.points[end.point].lines.push_back(li);
    describe_line(mesh, field, cube, options, chains[li], line);
  }
  merge_junction_links(mesh, graph, options);
  mark_spurious_features(mesh, graph, options);
  return graph;
}

std::size_t mark_spurious_features(const TetMesh& mesh, SingularityGraph& graph, const SingularityOptions& options) {
  std::size_t count = 0;
  for (SingularLine& line : graph.lines) {
    double edges = 0;
    for (TetId t : line.tets)
      for (const auto& lv : kLocalEdgeVertices) edges += norm(mesh.point(mesh.tet_vertex(t, lv[0])) - mesh.point(mesh.tet_vertex(t, lv[1])));
    line.edge_length = line.tets.empty() ? 0 : edges / (6.0 * static_cast<double>(line.tets.size()));
    const bool loop = line.ends[0].kind == LineEnd::Kind::loop;
    const double limit = loop ? options.spurious_loop_edges : options.spurious_line_edges;
    line.spurious = limit > 0 && line.length < limit * line.edge_length;
    count += line.spurious;
  }
  if (options.spurious_line_edges > 0)
    for (SingularPoint& point : graph.points)
      point.spurious = std::all_of(point.lines.begin(), point.lines.end(), [&](std::uint32_t l) { return graph.lines[l].spurious; });
  return count;
}

std::size_t SingularityGraph::spurious_lines() const {
  return static_cast<std::size_t>(std::count_if(lines.begin(), lines.end(), [](const SingularLine& l) { return l.spurious; }));
}
std::size_t SingularityGraph::spurious_points() const {
  return static_cast<std::size_t>(std::count_if(points.begin(), points.end(), [](const SingularPoint& p) { return p.spurious; }));
}
bool SingularityGraph::spurious_tet(TetId t) const {
  const std::uint32_t l = t.index() < tet_line.size() ? tet_line[t.index()] : kInvalidIndex;
  if (l != kInvalidIndex && l < lines.size()) return lines[l].spurious;
  const std::uint32_t p = t.index() < tet_point.size() ? tet_point[t.index()] : kInvalidIndex;
  return p != kInvalidIndex && p < points.size() && points[p].spurious;
}

std::size_t merge_junction_links(const TetMesh& mesh, SingularityGraph& graph, const SingularityOptions& options) {
  if (options.junction_link_tets <= 0 || graph.points.empty()) return 0;
  const std::size_t np = graph.points.size();
  std::vector<std::uint32_t> parent(np);
  for (std::uint32_t i = 0; i < np; ++i) parent[i] = i;
  const auto find = [&](std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  const auto unite = [&](std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  std::vector<char> link(graph.lines.size(), 0);
  std::size_t links = 0;
  for (std::uint32_t li = 0; li < graph.lines.size(); ++li) {
    const SingularLine& line = graph.lines[li];
    if (line.ends[0].kind != LineEnd::Kind::point || line.ends[1].kind != LineEnd::Kind::point) continue;
    if (line.tets.empty() || line.tets.size() > static_cast<std::size_t>(options.junction_link_tets)) continue;
    double edges = 0;
    for (TetId t : line.tets)
      for (const auto& lv : kLocalEdgeVertices) edges += norm(mesh.point(mesh.tet_vertex(t, lv[0])) - mesh.point(mesh.tet_vertex(t, lv[1])));
    const double h = edges / (6.0 * static_cast<double>(line.tets.size()));
    const std::uint32_t a = line.ends[0].point, b = line.ends[1].point;
    if (norm(graph.points[a].position - graph.points[b].position) > options.junction_link_edges * h) continue;
    link[li] = 1;
    ++links;
    unite(a, b);
    // A link tet beside another point's tet joins that point too (face-adjacent point tets are one point).
    for (TetId t : line.tets)
      for (int f = 0; f < 4; ++f) {
        const TetId nb = mesh.tet_neighbour(t, f);
        if (nb.valid() && graph.tet_point[nb.index()] != kInvalidIndex) unite(a, graph.tet_point[nb.index()]);
      }
  }
  if (links == 0) return 0;

  // New points: one per group, numbered by their lowest tet.
  std::vector<std::vector<TetId>> group_tets(np);
  std::vector<char> group_boundary(np, 0);
  for (std::uint32_t i = 0; i < np; ++i) {
    const std::uint32_t r = find(i);
    group_tets[r].insert(group_tets[r].end(), graph.points[i].tets.begin(), graph.points[i].tets.end());
    group_boundary[r] |= graph.points[i].boundary ? 1 : 0;
  }
  for (std::uint32_t li = 0; li < graph.lines.size(); ++li)
    if (link[li]) {
      const std::uint32_t r = find(graph.lines[li].ends[0].point);
      group_tets[r].insert(group_tets[r].end(), graph.lines[li].tets.begin(), graph.lines[li].tets.end());
    }
  std::vector<std::uint32_t> roots;
  for (std::uint32_t i = 0; i < np; ++i)
    if (find(i) == i) {
      std::sort(group_tets[i].begin(), group_tets[i].end());
      roots.push_back(i);
    }
  std::sort(roots.begin(), roots.end(), [&](std::uint32_t a, std::uint32_t b) { return group_tets[a].front() < group_tets[b].front(); });
  std::vector<std::uint32_t> new_index(np, kInvalidIndex);
  std::vector<SingularPoint> points;
  for (std::uint32_t r : roots) {
    new_index[r] = static_cast<std::uint32_t>(points.size());
    SingularPoint p;
    p.tets = std::move(group_tets[r]);
    Vec3 sum{};
    for (TetId t : p.tets) {
      sum = sum + mesh.tet_centroid(t);
      for (int f = 0; f < 4; ++f) p.boundary |= !mesh.tet_neighbour(t, f).valid();
    }
    p.boundary |= group_boundary[r] != 0;
    p.position = (1.0 / static_cast<double>(p.tets.size())) * sum;
    points.push_back(std::move(p));
  }
  for (std::uint32_t i = 0; i < np; ++i) new_index[i] = new_index[find(i)];

  // New lines: the others, in order; their ends at points renumbered.
  std::vector<SingularLine> lines;
  for (std::uint32_t li = 0; li < graph.lines.size(); ++li) {
    if (link[li]) {
      for (TetId t : graph.lines[li].tets) graph.tet_line[t.index()] = kInvalidIndex;
      continue;
    }
    SingularLine line = std::move(graph.lines[li]);
    for (LineEnd& end : line.ends)
      if (end.kind == LineEnd::Kind::point) {
        end.point = new_index[end.point];
        end.position = points[end.point].position;
      }
    for (TetId t : line.tets) graph.tet_line[t.index()] = static_cast<std::uint32_t>(lines.size());
    for (const LineEnd& end : line.ends)
      if (end.kind == LineEnd::Kind::point) points[end.point].lines.push_back(static_cast<std::uint32_t>(lines.size()));
    lines.push_back(std::move(line));
  }
  for (std::uint32_t pi = 0; pi < points.size(); ++pi)
    for (TetId t : points[pi].tets) {
      graph.tet_point[t.index()] = pi;
      graph.tet_class[t.index()] = TetSingularity::point;
    }
  graph.points = std::move(points);
  graph.lines = std::move(lines);
  return links;
}

}  // namespace dualblock
