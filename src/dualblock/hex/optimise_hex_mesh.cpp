#include "dualblock/hex/optimise_hex_mesh.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "dualblock/hex/hex_adjacency.h"
#include "dualblock/hex/hex_quality.h"

namespace dualblock {

namespace {

constexpr int kFrames = 9;  // 8 corners, then the centre
constexpr double kInfinity = std::numeric_limits<double>::infinity();

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Grid offsets of the VTK corners, and the three edges leaving each corner, right-handed (as Verdict).
constexpr std::array<std::array<int, 3>, 8> kBits = {
    {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
constexpr std::array<std::array<int, 3>, 8> kCornerEdges = {
    {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7}, {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}}};

int edge_axis(int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (kBits[a][k] != kBits[b][k]) return k;
  return 0;
}

// The frames a corner takes part in (its own corner frame, the three corners it ends an edge of,
// the centre) with its coefficient in each of their three columns.
struct FrameTerm {
  int frame = 0;
  std::array<double, 3> coef{};
};
using CornerTerms = std::array<std::array<FrameTerm, 5>, 8>;

CornerTerms make_corner_terms() {
  CornerTerms terms{};
  for (int v = 0; v < 8; ++v) {
    int n = 0;
    terms[v][n++] = {v, {-1.0, -1.0, -1.0}};
    for (int i = 0; i < 8; ++i)
      for (int k = 0; k < 3; ++k)
        if (kCornerEdges[i][k] == v) {
          FrameTerm t{i, {0, 0, 0}};
          t.coef[k] = 1.0;
          terms[v][n++] = t;
        }
    FrameTerm centre{8, {}};
    for (int k = 0; k < 3; ++k) centre.coef[k] = kBits[v][k] ? 1.0 : -1.0;
    terms[v][n++] = centre;
  }
  return terms;
}

// Per hex, the target length of the frame columns: the mean edge length along each hex axis.
using Target = std::array<double, 3>;

Target hex_target(const std::array<Vec3, 8>& p) {
  Target l{0, 0, 0};
  for (const auto& e : kHexEdges) l[edge_axis(e[0], e[1])] += 0.25 * norm(p[e[1]] - p[e[0]]);
  const double mean = (l[0] + l[1] + l[2]) / 3.0;
  for (double& x : l) x = std::max(x, 1e-3 * mean);
  return l;
}

// The hex axis of column k of frame f, and its weight (the centre's axes sum four edges).
constexpr std::array<std::array<int, 3>, kFrames> kColumnAxis = {
    {{0, 1, 2}, {1, 0, 2}, {0, 1, 2}, {1, 0, 2}, {1, 0, 2}, {0, 1, 2}, {1, 0, 2}, {0, 1, 2}, {0, 1, 2}}};

double column_scale(const Target& l, int f, int k) { return (f == 8 ? 4.0 : 1.0) * l[kColumnAxis[f][k]]; }

void frame_columns(const std::array<Vec3, 8>& p, int f, const Target& l, Vec3 t[3]) {
  if (f < 8) {
    for (int k = 0; k < 3; ++k) t[k] = (1.0 / column_scale(l, f, k)) * (p[kCornerEdges[f][k]] - p[f]);
    return;
  }
  for (int k = 0; k < 3; ++k) {
    Vec3 s{0, 0, 0};
    for (int c = 0; c < 8; ++c) s = kBits[c][k] ? s + p[c] : s - p[c];
    t[k] = (1.0 / column_scale(l, 8, k)) * s;
  }
}

double det3(const Vec3 t[3]) { return dot(t[0], cross(t[1], t[2])); }

// c^(-1/3) for c > 0: a bit-level first guess (within 4%) and Newton steps y <- y (4 - c y^3) / 3,
// quadratic, to full double precision; several times faster than std::cbrt and the same on every thread.
double inverse_cbrt(double c) {
  std::uint64_t bits;
  std::memcpy(&bits, &c, sizeof bits);
  bits = 0x553ef0ff289dd796ull - bits / 3;
  double y;
  std::memcpy(&y, &bits, sizeof y);
  for (int i = 0; i < 4; ++i) y = y * (4.0 - c * y * y * y) * (1.0 / 3.0);
  return y;
}

double chi(double d, double eps) { return 0.5 * (d + std::sqrt(eps * eps + d * d)); }

struct EnergyParams {
  double eps = 0;     // regulariser; 0: barrier
  double theta = 0.5; // volume weight
  // Quality stage: a move may not lower the worst Verdict scaled Jacobian of the node's hexes
  // unless that stays at or above this (the energy is a sum: it can trade the worst hex for the rest).
  double guard = -kInfinity;
};

// The frame's energy; with `g` (the moved node's coefficients in the columns, scaled) also adds its
// gradient and Hessian with respect to that node's position.
double frame_energy(const Vec3 t[3], const EnergyParams& ep, const double* g, Eigen::Vector3d* grad, Eigen::Matrix3d* hess) {
  const double F = dot(t[0], t[0]) + dot(t[1], t[1]) + dot(t[2], t[2]);
  const double D = det3(t);
  const double c = chi(D, ep.eps);
  if (!(c > 1e-300)) return kInfinity;
  const double a = (1 - ep.theta) / 3.0, b = ep.theta / 2.0;
  const double ir = inverse_cbrt(c), c23 = ir * ir;
  const double e = a * F * c23 + b * (D * D + 1) / c;
  if (g == nullptr) return e;
  const double r = std::sqrt(ep.eps * ep.eps + D * D);
  const double c1 = 0.5 * (1 + D / r), c2 = 0.5 * ep.eps * ep.eps / (r * r * r);
  const Vec3 n3 = g[0] * cross(t[1], t[2]) + g[1] * cross(t[2], t[0]) + g[2] * cross(t[0], t[1]);
  const Vec3 f3 = 2.0 * (g[0] * t[0] + g[1] * t[1] + g[2] * t[2]);
  const Eigen::Vector3d n(n3[0], n3[1], n3[2]), dF(f3[0], f3[1], f3[2]);
  const double s = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
  const double dg = 2 * D / c - (D * D + 1) * c1 / (c * c);
  const double ddg = 2 / c - 4 * D * c1 / (c * c) + (D * D + 1) * (2 * c1 * c1 / (c * c * c) - c2 / (c * c));
  *grad += a * (c23 * dF - (2.0 / 3.0) * F * c23 / c * c1 * n) + b * dg * n;
  *hess += a * (2 * s * c23 * Eigen::Matrix3d::Identity() - (2.0 / 3.0) * c23 / c * c1 * (dF * n.transpose() + n * dF.transpose()) +
                F * c23 * ((10.0 / 9.0) * c1 * c1 / (c * c) - (2.0 / 3.0) * c2 / c) * n * n.transpose()) +
           b * ddg * n * n.transpose();
  return e;
}

struct Context {
  Context(HexMesh& m, const BoundaryProjector& p, const HexOptimiseOptions& o) : mesh(m), projector(p), options(o) {}
  HexMesh& mesh;
  const BoundaryProjector& projector;
  const HexOptimiseOptions& options;
  CornerTerms terms = make_corner_terms();
  Csr hexes_of, neighbours, quads_of;
  std::vector<Target> target;  // per hex, set for the region's hexes

  std::array<Vec3, 8> corners(std::uint32_t h) const {
    std::array<Vec3, 8> c;
    for (int k = 0; k < 8; ++k) c[k] = mesh.points[mesh.hexes[h][k]];
    return c;
  }
};

// The energy of the frames node v takes part in, with v at x; gradient and Hessian when asked.
double node_energy(const Context& cx, std::uint32_t v, const Vec3& x, const EnergyParams& ep, Eigen::Vector3d* grad,
                   Eigen::Matrix3d* hess) {
  if (grad) grad->setZero(), hess->setZero();
  double e = 0;
  for (const std::uint32_t* h = cx.hexes_of.begin(v); h != cx.hexes_of.end(v); ++h) {
    std::array<Vec3, 8> p = cx.corners(*h);
    int lv = 0;
    while (cx.mesh.hexes[*h][lv] != v) ++lv;
    p[lv] = x;
    const Target& l = cx.target[*h];
    for (const FrameTerm& term : cx.terms[lv]) {
      Vec3 t[3];
      frame_columns(p, term.frame, l, t);
      double g[3];
      for (int k = 0; k < 3; ++k) g[k] = term.coef[k] / column_scale(l, term.frame, k);
      e += frame_energy(t, ep, grad ? g : nullptr, grad, hess);
      if (!std::isfinite(e)) return kInfinity;
    }
  }
  return e;
}

// The directions node v may move in (columns of the returned basis count: 0 fixed, 1, 2 or 3).
int free_directions(const Context& cx, std::uint32_t v, Eigen::Matrix3d& basis) {
  const Classification on = cx.mesh.point_on[v];
  const auto& pts = cx.mesh.points;
  if (on.dim == 3) {
    basis.setIdentity();
    return 3;
  }
  if (on.dim == 2) {
    Vec3 normal{0, 0, 0};
    for (const std::uint32_t* q = cx.quads_of.begin(v); q != cx.quads_of.end(v); ++q) {
      const auto& n = cx.mesh.boundary[*q].nodes;
      normal = normal + cross(pts[n[2]] - pts[n[0]], pts[n[3]] - pts[n[1]]);
    }
    if (!(norm(normal) > 0)) return 0;
    const Eigen::Vector3d nn = Eigen::Vector3d(normal[0], normal[1], normal[2]).normalized();
    const Eigen::Vector3d a = std::abs(nn[0]) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    basis.col(0) = nn.cross(a).normalized();
    basis.col(1) = nn.cross(basis.col(0));
    return 2;
  }
  if (on.dim == 1) {
    const GeometryModel& geometry = cx.projector.geometry();
    std::array<std::uint32_t, 3> along{};
    std::size_t found = 0;
    for (const std::uint32_t* w = cx.neighbours.begin(v); w != cx.neighbours.end(v) && found < 3; ++w) {
      const Classification& c = cx.mesh.point_on[*w];
      const bool ends = c.dim == 0 && std::find(geometry.vertices[c.id].curves.begin(), geometry.vertices[c.id].curves.end(),
                                                CurveId(on.id)) != geometry.vertices[c.id].curves.end();
      if ((c.dim == 1 && c.id == on.id) || ends) along[found++] = *w;
    }
    Vec3 t{0, 0, 0};
    if (found == 2) t = pts[along[1]] - pts[along[0]];
    if (found == 1) t = pts[along[0]] - pts[v];
    if (!(norm(t) > 0)) return 0;
    t = normalized(t);
    basis.col(0) = Eigen::Vector3d(t[0], t[1], t[2]);
    return 1;
  }
  return 0;
}

// The smallest Verdict scaled Jacobian of v's hexes with v at x (degenerate ones lowest).
double worst_incident(const Context& cx, std::uint32_t v, const Vec3& x) {
  double worst = kInfinity;
  for (const std::uint32_t* h = cx.hexes_of.begin(v); h != cx.hexes_of.end(v); ++h) {
    std::array<Vec3, 8> p = cx.corners(*h);
    for (int k = 0; k < 8; ++k)
      if (cx.mesh.hexes[*h][k] == v) p[k] = x;
    const double s = verdict_hex_scaled_jacobian(p);
    worst = std::min(worst, s >= kDegenerateScaledJacobian ? -2.0 : s);
  }
  return worst;
}

bool project_node(const Context& cx, const Classification& on, Vec3& p) {
  if (on.dim != 1 && on.dim != 2) return true;
  const ProjectionResult r = on.dim == 1 ? cx.projector.project_on_curve(CurveId(on.id), p)
                                         : cx.projector.project_on_surface(SurfaceId(on.id), p);
  if (!std::isfinite(r.distance)) return false;
  p = r.point;
  return true;
}

// One damped Newton step of node v in its free directions, kept if its energy drops. Returns
// how far the node moved (0: it stayed).
double move_node(Context& cx, std::uint32_t v, const EnergyParams& ep) {
  Eigen::Matrix3d basis = Eigen::Matrix3d::Zero();
  const int m = free_directions(cx, v, basis);
  if (m == 0) return 0;
  const Vec3 x0 = cx.mesh.points[v];
  Eigen::Vector3d grad;
  Eigen::Matrix3d hess;
  const double e0 = node_energy(cx, v, x0, ep, &grad, &hess);
  if (!std::isfinite(e0)) return 0;
  // Reduced system in the free directions; the unused ones get an identity row and no gradient.
  Eigen::Vector3d g = basis.transpose() * grad;
  Eigen::Matrix3d H = basis.transpose() * hess * basis;
  for (int i = m; i < 3; ++i) H(i, i) = 1, g[i] = 0;
  const double scale = std::max(H.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  Eigen::Vector3d delta = -g / scale;
  for (double shift = 0; shift <= 1e3 * scale; shift = shift == 0 ? 1e-8 * scale : 10 * shift) {
    const Eigen::LLT<Eigen::Matrix3d> llt(H + shift * Eigen::Matrix3d::Identity());
    if (llt.info() == Eigen::Success) {
      delta = -llt.solve(g);
      break;
    }
  }
  Eigen::Vector3d d = basis * delta;
  // A step longer than half the shortest incident edge would leap over the node's neighbours.
  double shortest = kInfinity;
  for (const std::uint32_t* w = cx.neighbours.begin(v); w != cx.neighbours.end(v); ++w)
    shortest = std::min(shortest, norm(cx.mesh.points[*w] - x0));
  if (!(d.norm() <= 0.5 * shortest)) d *= 0.5 * shortest / d.norm();
  // A step this short changes nothing the sweeps count (they wake nodes moving 1e-3 of an edge).
  if (!d.allFinite() || d.norm() < 1e-4 * shortest) return 0;
  const Classification on = cx.mesh.point_on[v];
  const double floor = ep.guard > -kInfinity ? std::min(ep.guard, worst_incident(cx, v, x0)) : -kInfinity;
  double alpha = 1;
  for (int tries = 0; tries < 8; ++tries, alpha *= 0.5) {
    Vec3 x{x0[0] + alpha * d[0], x0[1] + alpha * d[1], x0[2] + alpha * d[2]};
    if (!project_node(cx, on, x)) return 0;
    if (node_energy(cx, v, x, ep, nullptr, nullptr) < e0 && (floor == -kInfinity || worst_incident(cx, v, x) >= floor)) {
      cx.mesh.points[v] = x;  // safe: nodes of one colour share no hex, no other task reads v
      return norm(x - x0) / shortest;
    }
  }
  return 0;
}

// Raises the worst Verdict scaled Jacobian around v by a pattern search in its free directions
// (steps of 1/4, 1/16, 1/64 of its shortest edge, both ways): the energy's sum can leave the worst
// hex of a region below what a single node can give it. Returns whether v moved.
bool lift_worst(Context& cx, std::uint32_t v) {
  Eigen::Matrix3d basis = Eigen::Matrix3d::Zero();
  const int m = free_directions(cx, v, basis);
  if (m == 0) return false;
  const Vec3 x0 = cx.mesh.points[v];
  double shortest = kInfinity;
  for (const std::uint32_t* w = cx.neighbours.begin(v); w != cx.neighbours.end(v); ++w)
    shortest = std::min(shortest, norm(cx.mesh.points[*w] - x0));
  const Classification on = cx.mesh.point_on[v];
  Vec3 best = x0;
  double best_q = worst_incident(cx, v, x0);
  for (double step : {0.25, 0.0625, 0.015625})
    for (int k = 0; k < m; ++k)
      for (double sign : {1.0, -1.0}) {
        const Eigen::Vector3d d = sign * step * shortest * basis.col(k);
        Vec3 x{best[0] + d[0], best[1] + d[1], best[2] + d[2]};
        if (!project_node(cx, on, x)) continue;
        const double q = worst_incident(cx, v, x);
        if (q > best_q + 1e-9) best_q = q, best = x;
      }
  if (best == x0) return false;
  cx.mesh.points[v] = best;  // safe: nodes of one colour share no hex
  return true;
}

// Pattern-search sweeps over the nodes of the hexes below the target quality (`poor`, rechecked each sweep).
std::size_t lift_worst_hexes(Context& cx, const std::vector<std::uint32_t>& poor, int sweeps) {
  const HexMesh& mesh = cx.mesh;
  std::size_t moves = 0;
  double last_worst = -kInfinity;
  for (int s = 0; s < sweeps; ++s) {
    std::vector<char> nodes(mesh.points.size(), 0);
    bool any = false;
    double worst = kInfinity;
    for (std::uint32_t h : poor) {
      const double q = verdict_hex_scaled_jacobian(cx.corners(h));
      worst = std::min(worst, q);
      if (q < cx.options.target_quality)
        for (std::uint32_t v : mesh.hexes[h])
          nodes[v] = mesh.point_on[v].dim != 0 && !(v < cx.options.fixed.size() && cx.options.fixed[v]), any = true;
    }
    // Done when no poor hex is left, or the worst of them rose by less than 1e-4 in five sweeps
    // (the rest of the sweeps would only polish hexes above it).
    if (!any || (s % 5 == 0 && s > 0 && worst < last_worst + 1e-4)) break;
    if (s % 5 == 0) last_worst = worst;
    std::size_t moved = 0;
    for (const auto& cls : colour_classes(mesh, cx.hexes_of, nodes)) {
      std::atomic<std::size_t> count{0};
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cls.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
        std::size_t local = 0;
        for (std::size_t i = r.begin(); i < r.end(); ++i) local += lift_worst(cx, cls[i]);
        count += local;
      });
      moved += count;
    }
    moves += moved;
    if (moved == 0) break;
  }
  return moves;
}

// Energy and smallest frame determinant over the hexes.
// With `hex_dmin`, also each hex's smallest one (indexed as `hexes`).
std::pair<double, double> region_energy(const Context& cx, const std::vector<std::uint32_t>& hexes, const EnergyParams& ep,
                                        std::vector<double>* hex_dmin = nullptr) {
  std::vector<double> e(hexes.size()), d(hexes.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, hexes.size(), 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const auto p = cx.corners(hexes[i]);
      double sum = 0, lowest = kInfinity;
      for (int f = 0; f < kFrames; ++f) {
        Vec3 t[3];
        frame_columns(p, f, cx.target[hexes[i]], t);
        lowest = std::min(lowest, det3(t));
        sum += frame_energy(t, ep, nullptr, nullptr, nullptr);
      }
      e[i] = sum, d[i] = lowest;
    }
  });
  double energy = 0, dmin = kInfinity;  // serial sums: the same for any thread count
  for (std::size_t i = 0; i < hexes.size(); ++i) energy += e[i], dmin = std::min(dmin, d[i]);
  if (hex_dmin) hex_dmin->swap(d);
  return {energy, dmin};
}

// One Gauss-Seidel sweep over the active nodes; afterwards the active ones are those that moved
// (more than `still` of their shortest edge) and their neighbours.
std::size_t sweep(Context& cx, const std::vector<std::vector<std::uint32_t>>& classes, const std::vector<char>& movable,
                  const EnergyParams& ep, double still, std::vector<char>& active) {
  std::vector<char> moved(active.size(), 0);
  for (const auto& nodes : classes)
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nodes.size(), 64), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i)
        if (active[nodes[i]]) moved[nodes[i]] = move_node(cx, nodes[i], ep) > still;  // each task writes its own nodes
    });
  std::fill(active.begin(), active.end(), 0);
  std::size_t moves = 0;
  for (std::uint32_t v = 0; v < moved.size(); ++v) {
    if (!moved[v]) continue;
    ++moves;
    active[v] = 1;
    for (const std::uint32_t* w = cx.neighbours.begin(v); w != cx.neighbours.end(v); ++w) active[*w] = movable[*w];
  }
  return moves;
}

std::size_t classes_size(const std::vector<std::vector<std::uint32_t>>& classes) {
  std::size_t n = 0;
  for (const auto& c : classes) n += c.size();
  return n;
}

// The region: nodes of the hexes whose scaled Jacobian is below `below` (degenerate ones
// included), grown by `rings` layers of hexes.
std::vector<char> region_nodes(const Context& cx, const std::vector<double>& sj, double below, int rings) {
  const HexMesh& mesh = cx.mesh;
  std::vector<char> in(mesh.points.size(), 0);
  std::vector<std::uint32_t> front;
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h)
    if (sj[h] < below || sj[h] >= kDegenerateScaledJacobian)
      for (std::uint32_t v : mesh.hexes[h])
        if (!in[v]) in[v] = 1, front.push_back(v);
  for (int ring = 0; ring < rings; ++ring) {
    std::vector<std::uint32_t> next;
    for (std::uint32_t v : front)
      for (const std::uint32_t* h = cx.hexes_of.begin(v); h != cx.hexes_of.end(v); ++h)
        for (std::uint32_t w : mesh.hexes[*h])
          if (!in[w]) in[w] = 1, next.push_back(w);
    std::sort(next.begin(), next.end());
    front.swap(next);
  }
  const std::vector<char>& fixed = cx.options.fixed;
  for (std::size_t v = 0; v < mesh.points.size(); ++v)
    if (mesh.point_on[v].dim == 0 || cx.hexes_of.size(static_cast<std::uint32_t>(v)) == 0 || (v < fixed.size() && fixed[v])) in[v] = 0;
  return in;
}

// The hexes touching a movable node, ascending.
std::vector<std::uint32_t> region_hexes(const Context& cx, const std::vector<char>& movable) {
  const HexMesh& mesh = cx.mesh;
  std::vector<char> hex_in(mesh.hexes.size(), 0);
  for (std::uint32_t v = 0; v < mesh.points.size(); ++v)
    if (movable[v])
      for (const std::uint32_t* h = cx.hexes_of.begin(v); h != cx.hexes_of.end(v); ++h) hex_in[*h] = 1;
  std::vector<std::uint32_t> hexes;
  for (std::uint32_t h = 0; h < mesh.hexes.size(); ++h)
    if (hex_in[h]) hexes.push_back(h);
  return hexes;
}

void add_pass(HexOptimiseReport& report, const char* pass) {
  if (std::find(report.passes.begin(), report.passes.end(), pass) == report.passes.end()) report.passes.push_back(pass);
}

// Untangling of one region: Gauss-Seidel sweeps with the regulariser lowered after each (the
// paper's rule) until every frame of the region is positive, the regulariser vanishes, or the count
// of inverted hexes has not dropped for `stall_iterations` updates (a fold the region cannot undo,
// as at a flat block angle: more updates only flatten it further).
// `decrease`: the least relative energy decrease the regulariser rule assumes (the paper's sigma):
// larger lowers the regulariser faster.
void untangle_region(Context& cx, const std::vector<char>& movable, double decrease, HexOptimiseReport& report,
                     const Callbacks& callbacks) {
  const HexMesh& mesh = cx.mesh;
  const auto classes = colour_classes(mesh, cx.hexes_of, movable);
  const std::vector<std::uint32_t> hexes = region_hexes(cx, movable);
  EnergyParams ep;
  ep.theta = cx.options.volume_weight;
  std::vector<double> hex_dmin;
  auto [energy, dmin] = region_energy(cx, hexes, ep, &hex_dmin);
  if (dmin > 0) return;
  add_pass(report, "untangle");
  std::vector<char> active = movable;
  // Nodes of the hexes whose frames the regulariser changes (D below a few eps) wake up.
  auto wake_near_degenerate = [&](double level) {
    for (std::size_t i = 0; i < hexes.size(); ++i)
      if (hex_dmin[i] < level)
        for (std::uint32_t v : mesh.hexes[hexes[i]]) active[v] = movable[v];
  };
  auto inverted = [&] { return std::count_if(hex_dmin.begin(), hex_dmin.end(), [](double d) { return !(d > 0); }); };
  std::ptrdiff_t fewest = inverted();
  int since_fewer = 0;
  ep.eps = std::sqrt(1e-10 + 0.04 * dmin * dmin);
  energy = region_energy(cx, hexes, ep).first;
  for (int it = 0; it < cx.options.untangle_iterations; ++it) {
    report.moves += sweep(cx, classes, movable, ep, 1e-2, active);
    ++report.untangle_iterations;
    const auto [e, d] = region_energy(cx, hexes, ep, &hex_dmin);
    callbacks.report_progress("hex: untangling", double(it + 1) / cx.options.untangle_iterations);
    dmin = d;
    if (dmin > 0) break;
    const std::ptrdiff_t now = inverted();
    since_fewer = now < fewest ? 0 : since_fewer + 1;
    fewest = std::min(fewest, now);
    if (ep.eps < 1e-6 || since_fewer >= cx.options.stall_iterations) break;
    const double sigma = std::max(1 - e / energy, decrease);
    const double mu = (1 - sigma) * chi(dmin, ep.eps);
    ep.eps = dmin < mu ? 2 * std::sqrt(mu * (mu - dmin)) : 1e-10;
    energy = region_energy(cx, hexes, ep).first;
    wake_near_degenerate(10 * ep.eps);
  }
}

// Barrier sweeps over one region (e = 0: no sweep inverts a hex), guarded so the worst hex
// around a node stays at or above min(target_quality, its value before).
void improve_region(Context& cx, const std::vector<char>& movable, HexOptimiseReport& report, const Callbacks& callbacks) {
  const auto classes = colour_classes(cx.mesh, cx.hexes_of, movable);
  const std::vector<std::uint32_t> hexes = region_hexes(cx, movable);
  EnergyParams ep;
  ep.theta = cx.options.volume_weight;
  ep.guard = cx.options.target_quality;
  double energy = region_energy(cx, hexes, ep).first;
  add_pass(report, "quality");
  std::vector<char> active = movable;
  for (int s = 0; s < cx.options.quality_sweeps; ++s) {
    const std::size_t moves = sweep(cx, classes, movable, ep, 1e-2, active);
    report.moves += moves;
    ++report.quality_sweeps;
    const double e = region_energy(cx, hexes, ep).first;
    callbacks.report_progress("hex: optimising", double(s + 1) / cx.options.quality_sweeps);
    // With inverted frames left the energy is infinite: the sweeps still improve the valid part.
    if (moves * 20 < classes_size(classes) || (std::isfinite(e) && std::isfinite(energy) && energy - e < 1e-4 * energy)) break;
    energy = e;
  }
}

Status check_inputs(const HexMesh& mesh, const GeometryModel& geometry, const HexOptimiseOptions& options) {
  if (!(options.target_quality >= -1 && options.target_quality <= 1.5) || options.rings < 0 || options.untangle_rings < 0 || options.stall_iterations < 1 || options.max_retries < 0 ||
      options.untangle_iterations < 0 || options.quality_sweeps < 0 || options.lift_sweeps < 0 || !(options.volume_weight >= 0 && options.volume_weight < 1))
    return Error{ErrorKind::usage, "hex optimisation: an option is out of range (target_quality in [-1, 1.5], rings, restarts, "
                                   "iterations and sweeps >= 0, volume_weight in [0, 1))"};
  if (mesh.point_on.size() != mesh.points.size())
    return internal_error(fmt::format("hex optimisation: {} classifications for {} points", mesh.point_on.size(), mesh.points.size()));
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h)
    for (std::uint32_t v : mesh.hexes[h])
      if (v >= mesh.points.size()) return internal_error(fmt::format("hex optimisation: hex {} refers to missing point {}", h, v));
  for (std::size_t v = 0; v < mesh.points.size(); ++v) {
    const Classification& c = mesh.point_on[v];
    if ((c.dim == 0 && c.id >= geometry.vertices.size()) || (c.dim == 1 && c.id >= geometry.curves.size()) ||
        (c.dim == 2 && c.id >= geometry.surfaces.size()) || c.dim > 3)
      return internal_error(fmt::format("hex optimisation: point {} is classified on a missing entity", v));
  }
  for (const BoundaryQuad& q : mesh.boundary)
    for (std::uint32_t v : q.nodes)
      if (v >= mesh.points.size()) return internal_error(fmt::format("hex optimisation: a boundary quad refers to missing point {}", v));
  return Ok{};
}

Csr node_quads(const HexMesh& mesh) {
  Csr c;
  c.offsets.assign(mesh.points.size() + 1, 0);
  for (const BoundaryQuad& q : mesh.boundary)
    for (std::uint32_t v : q.nodes) ++c.offsets[v + 1];
  for (std::size_t i = 1; i < c.offsets.size(); ++i) c.offsets[i] += c.offsets[i - 1];
  c.items.resize(c.offsets.back());
  std::vector<std::uint32_t> fill(c.offsets.begin(), c.offsets.end() - 1);
  for (std::uint32_t q = 0; q < mesh.boundary.size(); ++q)
    for (std::uint32_t v : mesh.boundary[q].nodes) c.items[fill[v]++] = q;
  return c;
}

}  // namespace

Expected<HexOptimiseReport> optimise_hex_mesh(HexMesh& mesh, const BoundaryProjector& projector, const HexOptimiseOptions& options,
                                              const Callbacks& callbacks) {
  if (auto ok = check_inputs(mesh, projector.geometry(), options); !ok) return ok.error();
  HexOptimiseReport report;
  HexQuality q = measure_hex_quality(mesh, nullptr);
  report.inverted_before = q.inverted;
  report.min_scaled_jacobian_before = q.min_scaled_jacobian;
  report.mean_scaled_jacobian_before = q.mean_scaled_jacobian;
  Context cx(mesh, projector, options);
  bool poor = false;
  for (double s : q.scaled_jacobian) poor = poor || s < options.target_quality || s >= kDegenerateScaledJacobian;
  if (poor) {
    cx.hexes_of = node_hexes(mesh);
    cx.neighbours = node_neighbours(mesh, cx.hexes_of);
    cx.quads_of = node_quads(mesh);
    cx.target.resize(mesh.hexes.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.hexes.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t h = r.begin(); h < r.end(); ++h) cx.target[h] = hex_target(cx.corners(static_cast<std::uint32_t>(h)));
    });
    // Untangling around the inverted hexes only. While hexes stay inverted: again around those
    // left, on twice the rings (S7 at cells 8: 0.27 where a restart gives 0.19); then from the
    // interpolated mesh again, lowering the regulariser faster (slow lowering lets the sweeps drift
    // the region around a fold: S7 at 130k hexes keeps 4 inverted, fast lowering none).
    const std::vector<double> interpolated_sj = q.scaled_jacobian;
    const std::vector<Vec3> interpolated = mesh.points;
    std::vector<Vec3> best = mesh.points;
    HexQuality best_q = q;
    auto start = std::chrono::steady_clock::now();
    for (int attempt = 0; q.inverted > 0 && attempt <= options.max_retries; ++attempt) {
      const bool restart = attempt > 0 && attempt % 2 == 0;
      if (restart) ++report.restarts, mesh.points = interpolated;
      const int rings = attempt % 2 == 1 ? 2 * options.untangle_rings : options.untangle_rings;
      const std::vector<char> movable = region_nodes(cx, restart ? interpolated_sj : q.scaled_jacobian, 1e-300, rings);
      report.region_nodes = static_cast<std::size_t>(std::count(movable.begin(), movable.end(), char(1)));
      untangle_region(cx, movable, std::min(0.1 + 0.1 * attempt, 0.5), report, callbacks);
      q = measure_hex_quality(mesh, nullptr);
      // The best attempt is kept: fewest inverted, then the higher minimum.
      if (attempt == 0 || q.inverted < best_q.inverted ||
          (q.inverted == best_q.inverted && q.min_scaled_jacobian > best_q.min_scaled_jacobian))
        best = mesh.points, best_q = q;
    }
    if (report.untangle_iterations > 0 && mesh.points != best) mesh.points = best, q = best_q;
    report.untangle_seconds = seconds_since(start);
    start = std::chrono::steady_clock::now();
    const std::vector<char> movable = region_nodes(cx, q.scaled_jacobian, options.target_quality, options.rings);
    report.region_nodes = std::max<std::size_t>(report.region_nodes, std::count(movable.begin(), movable.end(), char(1)));
    improve_region(cx, movable, report, callbacks);
    q = measure_hex_quality(mesh, nullptr);
    report.quality_seconds = seconds_since(start);
    std::vector<std::uint32_t> poor;
    for (std::uint32_t h = 0; h < mesh.hexes.size(); ++h)
      if (q.scaled_jacobian[h] > 0 && q.scaled_jacobian[h] < options.target_quality) poor.push_back(h);
    if (!poor.empty() && options.lift_sweeps > 0) {
      report.passes.push_back("lift");
      const auto start = std::chrono::steady_clock::now();
      report.moves += lift_worst_hexes(cx, poor, options.lift_sweeps);
      report.lift_seconds = seconds_since(start);
      q = measure_hex_quality(mesh, nullptr);
    }
  }
  report.inverted_after = q.inverted;
  report.min_scaled_jacobian_after = q.min_scaled_jacobian;
  report.mean_scaled_jacobian_after = q.mean_scaled_jacobian;
  return report;
}

}  // namespace dualblock
