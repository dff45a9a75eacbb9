#include "dualblock/frame/frame_laplacian.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/CholmodSupport>
#include <Eigen/LU>
#include <Eigen/Sparse>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace dualblock::frame_detail {
namespace {

// Fixed chunks: every reduction adds per-chunk partial sums in chunk order, whatever the threads.
constexpr std::size_t kChunk = 1024;

template <class F>
void for_chunks(std::size_t n, F&& f) {
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c) f(c * kChunk, std::min(n, (c + 1) * kChunk));
  });
}

// f(begin, end) returns the partial sum of a chunk.
template <class F>
double sum_chunks(std::size_t n, F&& f) {
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<double> partial(chunks, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c) partial[c] = f(c * kChunk, std::min(n, (c + 1) * kChunk));
  });
  double s = 0;
  for (double p : partial) s += p;
  return s;
}

Eigen::Vector3d to_eigen(const Vec3& p) { return {p[0], p[1], p[2]}; }

}  // namespace

std::vector<double> edge_weights(const TetMesh& mesh, EdgeWeights kind) {
  std::vector<double> w(mesh.num_edges(), kind == EdgeWeights::uniform ? 1.0 : 0.0);
  if (kind == EdgeWeights::uniform || w.empty()) return w;
  // Stiffness of the P1 Laplacian: K_ij = V grad(phi_i).grad(phi_j); the edge weight is -K_ij.
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    const auto v = mesh.tet_vertices(TetId(static_cast<std::uint32_t>(t)));
    const Eigen::Vector3d p0 = to_eigen(mesh.point(v[0]));
    Eigen::Matrix3d j;
    for (int k = 0; k < 3; ++k) j.col(k) = to_eigen(mesh.point(v[k + 1])) - p0;
    const double volume = j.determinant() / 6.0;
    if (!(volume > 0)) continue;
    const Eigen::Matrix3d inv = j.inverse();  // rows: gradients of phi_1..phi_3
    std::array<Eigen::Vector3d, 4> g;
    g[1] = inv.row(0).transpose();
    g[2] = inv.row(1).transpose();
    g[3] = inv.row(2).transpose();
    g[0] = -(g[1] + g[2] + g[3]);
    for (int e = 0; e < 6; ++e) {
      const int a = kLocalEdgeVertices[e][0], b = kLocalEdgeVertices[e][1];
      w[mesh.tet_edge(TetId(static_cast<std::uint32_t>(t)), e).index()] -= volume * g[a].dot(g[b]);
    }
  }
  double positive = 0;
  for (double x : w) positive += std::max(x, 0.0);
  const double floor = 1e-3 * positive / static_cast<double>(w.size());
  for (double& x : w) x = std::max(x, floor);
  return w;
}

std::vector<double> lumped_mass(const TetMesh& mesh) {
  std::vector<double> m(mesh.num_vertices(), 0.0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    const TetId id(static_cast<std::uint32_t>(t));
    const double q = mesh.tet_volume(id) / 4.0;
    for (VertexId v : mesh.tet_vertices(id)) m[v.index()] += q;
  }
  return m;
}

VertexGraph vertex_graph(const TetMesh& mesh, const std::vector<double>& edge_weights, const std::vector<std::uint32_t>& order) {
  VertexGraph g;
  const std::size_t nv = mesh.num_vertices();
  const bool renumber = !order.empty();
  std::vector<std::uint32_t> inverse;
  if (renumber) {
    inverse.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) inverse[order[i]] = static_cast<std::uint32_t>(i);
  }
  const auto old_of = [&](std::size_t i) { return VertexId(renumber ? order[i] : static_cast<std::uint32_t>(i)); };
  g.offsets.assign(nv + 1, 0);
  for (std::size_t i = 0; i < nv; ++i) {
    g.offsets[i + 1] = g.offsets[i] + static_cast<std::uint32_t>(mesh.vertex_edges(old_of(i)).size());
  }
  g.neighbours.resize(g.offsets[nv]);
  g.weights.resize(g.offsets[nv]);
  for (std::size_t i = 0; i < nv; ++i) {
    std::uint32_t k = g.offsets[i];
    const VertexId vid = old_of(i);
    for (EdgeId e : mesh.vertex_edges(vid)) {
      const auto ev = mesh.edge_vertices(e);
      const std::uint32_t other = (ev[0] == vid ? ev[1] : ev[0]).value;
      g.neighbours[k] = renumber ? inverse[other] : other;
      g.weights[k] = edge_weights[e.index()];
      ++k;
    }
  }
  return g;
}

std::vector<std::uint32_t> locality_order(const TetMesh& mesh) {
  const std::size_t nv = mesh.num_vertices();
  std::vector<std::uint32_t> order;
  order.reserve(nv);
  std::vector<std::uint8_t> seen(nv, 0);
  for (std::size_t start = 0; start < nv; ++start) {
    if (seen[start]) continue;
    seen[start] = 1;
    std::size_t head = order.size();
    order.push_back(static_cast<std::uint32_t>(start));
    while (head < order.size()) {
      const VertexId v(order[head++]);
      for (EdgeId e : mesh.vertex_edges(v)) {
        const auto ev = mesh.edge_vertices(e);
        const VertexId w = ev[0] == v ? ev[1] : ev[0];
        if (!seen[w.index()]) {
          seen[w.index()] = 1;
          order.push_back(w.value);
        }
      }
    }
  }
  return order;
}

double dot(const std::vector<SH9>& a, const std::vector<SH9>& b) {
  return sum_chunks(a.size(), [&](std::size_t begin, std::size_t end) {
    double s = 0;
    for (std::size_t v = begin; v < end; ++v) s += a[v].dot(b[v]);
    return s;
  });
}

// The assembled reduced matrix and its factor. Unknowns: 9 per free vertex, 2 per normal vertex,
// in vertex order.
struct ConstrainedSystem::Cholmod {
  std::vector<std::int64_t> start;  // #V, -1 on fixed vertices
  std::size_t size = 0;
  bool analysed = false;
  // LL^T, not the LDL^T that CHOLMOD picks for small matrices in auto mode: LDL^T would factor an
  // indefinite matrix without complaint.
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> factor;
};

ConstrainedSystem::ConstrainedSystem(const VertexGraph& graph, const std::vector<double>& mass, const ConstrainedSpace& space,
                                     LinearSolver solver)
    : graph_(graph), mass_(mass), space_(space), solver_(solver) {
  weight_sum_.assign(space_.num_vertices(), 0.0);
  for (std::size_t v = 0; v < space_.num_vertices(); ++v) {
    for (std::uint32_t k = graph_.offsets[v]; k < graph_.offsets[v + 1]; ++k) weight_sum_[v] += graph_.weights[k];
  }
  if (solver_ == LinearSolver::cholmod) {
    cholmod_ = std::make_unique<Cholmod>();
    cholmod_->factor.cholmod().print = 0;  // the library never prints
    cholmod_->start.assign(space_.num_vertices(), -1);
    std::int64_t n = 0;
    for (std::size_t v = 0; v < space_.num_vertices(); ++v) {
      if (space_.kind[v] == DofKind::fixed) continue;
      cholmod_->start[v] = n;
      n += space_.kind[v] == DofKind::free ? 9 : 2;
    }
    cholmod_->size = static_cast<std::size_t>(n);
  }
}

ConstrainedSystem::~ConstrainedSystem() = default;

Status ConstrainedSystem::set_operator(double alpha, double beta) {
  alpha_ = alpha;
  beta_ = beta;
  const std::size_t nv = space_.num_vertices();
  inverse_diagonal_.assign(nv, 0.0);
  for (std::size_t v = 0; v < nv; ++v) {
    if (space_.kind[v] == DofKind::fixed) continue;
    const double d = alpha * mass_[v] + beta * weight_sum_[v];
    if (!(d > 0)) return internal_error("frame field: vertex " + std::to_string(v) + " has no diagonal term in the constrained system");
    inverse_diagonal_[v] = 1.0 / d;
  }
  if (solver_ != LinearSolver::cholmod) return Ok{};
  Cholmod& c = *cholmod_;
  if (c.size == 0) return Ok{};
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(graph_.neighbours.size() * 5 + c.size);
  for (std::size_t v = 0; v < nv; ++v) {
    if (c.start[v] < 0) continue;
    const int sv = static_cast<int>(c.start[v]);
    const bool fv = space_.kind[v] == DofKind::free;
    const int nvd = fv ? 9 : 2;
    const double d = 1.0 / inverse_diagonal_[v];
    for (int k = 0; k < nvd; ++k) triplets.emplace_back(sv + k, sv + k, d);
    for (std::uint32_t k = graph_.offsets[v]; k < graph_.offsets[v + 1]; ++k) {
      const std::uint32_t j = graph_.neighbours[k];
      if (c.start[j] < 0 || c.start[j] > c.start[v]) continue;  // lower triangle: j's block before v's
      const int sj = static_cast<int>(c.start[j]);
      const double w = -beta * graph_.weights[k];
      const bool fj = space_.kind[j] == DofKind::free;
      if (fv && fj) {
        for (int i = 0; i < 9; ++i) triplets.emplace_back(sv + i, sj + i, w);
      } else if (fv) {  // I9^T B_j
        const auto& bj = space_.normal_basis[space_.normal_index[j]];
        for (int i = 0; i < 9; ++i)
          for (int l = 0; l < 2; ++l) triplets.emplace_back(sv + i, sj + l, w * bj[l][i]);
      } else if (fj) {  // B_v^T I9
        const auto& bv = space_.normal_basis[space_.normal_index[v]];
        for (int l = 0; l < 2; ++l)
          for (int i = 0; i < 9; ++i) triplets.emplace_back(sv + l, sj + i, w * bv[l][i]);
      } else {  // B_v^T B_j
        const auto& bv = space_.normal_basis[space_.normal_index[v]];
        const auto& bj = space_.normal_basis[space_.normal_index[j]];
        for (int l = 0; l < 2; ++l)
          for (int m = 0; m < 2; ++m) triplets.emplace_back(sv + l, sj + m, w * bv[l].dot(bj[m]));
      }
    }
  }
  const int n = static_cast<int>(c.size);
  Eigen::SparseMatrix<double> a(n, n);
  a.setFromTriplets(triplets.begin(), triplets.end());
  if (!c.analysed) {
    c.factor.analyzePattern(a);
    if (c.factor.info() != Eigen::Success) return internal_error("frame field: CHOLMOD analysis failed");
    c.analysed = true;
  }
  c.factor.factorize(a);
  if (c.factor.info() != Eigen::Success) {
    return internal_error("frame field: CHOLMOD factorisation failed (the constrained system of " + std::to_string(n) +
                          " unknowns is not positive definite)");
  }
  return Ok{};
}

void ConstrainedSystem::apply(const std::vector<SH9>& x, std::vector<SH9>& y) const { apply(x, y, alpha_, beta_); }

void ConstrainedSystem::apply(const std::vector<SH9>& x, std::vector<SH9>& y, double alpha, double beta) const {
  y.resize(space_.num_vertices());
  apply_and_dot(x, y, alpha, beta);
}

// The hot loop of CG: raw 9-double rows (SH9 is 9 contiguous doubles, no padding) so that the
// compiler vectorises the gather. Returns x.y (chunk-ordered).
double ConstrainedSystem::apply_and_dot(const std::vector<SH9>& x, std::vector<SH9>& y, double alpha, double beta) const {
  static_assert(sizeof(SH9) == 9 * sizeof(double));
  const std::size_t nv = space_.num_vertices();
  const double* xd = x.data()->data();
  double* yd = y.data()->data();
  const std::uint32_t* offsets = graph_.offsets.data();
  const std::uint32_t* nbr = graph_.neighbours.data();
  const double* wt = graph_.weights.data();
  return sum_chunks(nv, [&](std::size_t begin, std::size_t end) {
    double dot_sum = 0;
    for (std::size_t v = begin; v < end; ++v) {
      double* out = yd + 9 * v;
      if (space_.kind[v] == DofKind::fixed) {
        for (int i = 0; i < 9; ++i) out[i] = 0;
        continue;
      }
      // Components 0..7 as one fixed-size Eigen vector (vectorised), component 8 apart.
      using V8 = Eigen::Matrix<double, 8, 1>;
      V8 s8 = V8::Zero();
      double s9 = 0;
      for (std::uint32_t k = offsets[v]; k < offsets[v + 1]; ++k) {
        const double w = wt[k];
        const double* xj = xd + 9 * std::size_t(nbr[k]);
        s8.noalias() += w * Eigen::Map<const V8>(xj);
        s9 += w * xj[8];
      }
      const double d = alpha * mass_[v] + beta * weight_sum_[v];
      const double* xv = xd + 9 * v;
      Eigen::Map<V8> out8(out);
      out8 = d * Eigen::Map<const V8>(xv) - beta * s8;
      out[8] = d * xv[8] - beta * s9;
      if (space_.kind[v] == DofKind::normal) {
        const auto& b = space_.normal_basis[space_.normal_index[v]];
        double c0 = 0, c1 = 0;
        for (int i = 0; i < 9; ++i) c0 += b[0][i] * out[i], c1 += b[1][i] * out[i];
        for (int i = 0; i < 9; ++i) out[i] = c0 * b[0][i] + c1 * b[1][i];
      }
      for (int i = 0; i < 9; ++i) dot_sum += xv[i] * out[i];
    }
    return dot_sum;
  });
}

Expected<ConstrainedSystem::SolveInfo> ConstrainedSystem::solve(const std::vector<SH9>& b, std::vector<SH9>& x,
                                                                  double tolerance, int max_iterations) const {
  const std::size_t nv = space_.num_vertices();
  x.resize(nv, SH9::Zero());
  SolveInfo info;
  if (solver_ == LinearSolver::cholmod) {
    const Cholmod& c = *cholmod_;
    if (c.size == 0) {
      for (auto& xv : x) xv.setZero();
      return info;
    }
    Eigen::VectorXd rhs(static_cast<Eigen::Index>(c.size));
    for (std::size_t v = 0; v < nv; ++v) {
      if (c.start[v] < 0) continue;
      if (space_.kind[v] == DofKind::free) {
        rhs.segment<9>(c.start[v]) = b[v];
      } else {
        const auto& bv = space_.normal_basis[space_.normal_index[v]];
        rhs[c.start[v]] = bv[0].dot(b[v]);
        rhs[c.start[v] + 1] = bv[1].dot(b[v]);
      }
    }
    const Eigen::VectorXd sol = c.factor.solve(rhs);
    if (c.factor.info() != Eigen::Success) return internal_error("frame field: CHOLMOD solve failed");
    for (std::size_t v = 0; v < nv; ++v) {
      if (c.start[v] < 0) {
        x[v].setZero();
      } else if (space_.kind[v] == DofKind::free) {
        x[v] = sol.segment<9>(c.start[v]);
      } else {
        const auto& bv = space_.normal_basis[space_.normal_index[v]];
        x[v] = bv[0] * sol[c.start[v]] + bv[1] * sol[c.start[v] + 1];
      }
    }
    return info;
  }

  // Jacobi-preconditioned CG in the embedded coordinates (P^T A P is symmetric there: the normal
  // projector is applied on both sides, and D^-1 is a scalar per vertex, which keeps span(B_v)).
  const double bnorm2 = sum_chunks(nv, [&](std::size_t begin, std::size_t end) {
    double s = 0;
    for (std::size_t v = begin; v < end; ++v) s += inverse_diagonal_[v] * b[v].squaredNorm();
    return s;
  });
  if (!(bnorm2 > 0)) {
    for (auto& xv : x) xv.setZero();
    return info;
  }
  const double target = tolerance * tolerance * bnorm2;
  for (std::size_t v = 0; v < nv; ++v) {
    if (space_.kind[v] == DofKind::fixed) x[v].setZero();  // the warm start must lie in the space
  }
  std::vector<SH9> r(nv), z(nv), p(nv), q(nv);
  apply_and_dot(x, r, alpha_, beta_);
  double rz = sum_chunks(nv, [&](std::size_t begin, std::size_t end) {
    double s = 0;
    for (std::size_t v = begin; v < end; ++v) {
      r[v] = b[v] - r[v];
      z[v] = inverse_diagonal_[v] * r[v];
      p[v] = z[v];
      s += r[v].dot(z[v]);
    }
    return s;
  });
  info.converged = false;
  for (int it = 0; it <= max_iterations; ++it) {
    if (rz <= target) {
      info.converged = true;
      break;
    }
    if (it == max_iterations) break;
    const double pq = apply_and_dot(p, q, alpha_, beta_);
    if (!(pq > 0) || !std::isfinite(pq)) {
      return internal_error("frame field: conjugate gradients broke down (the constrained system is not positive definite)");
    }
    const double step = rz / pq;
    const double rz_next = sum_chunks(nv, [&](std::size_t begin, std::size_t end) {
      double s = 0;
      for (std::size_t v = begin; v < end; ++v) {
        x[v] += step * p[v];
        r[v] -= step * q[v];
        z[v] = inverse_diagonal_[v] * r[v];
        s += r[v].dot(z[v]);
      }
      return s;
    });
    const double beta = rz_next / rz;
    rz = rz_next;
    for_chunks(nv, [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v) p[v] = z[v] + beta * p[v];
    });
    info.iterations = it + 1;
  }
  info.residual = std::sqrt(std::max(rz, 0.0) / bnorm2);
  return info;
}

}  // namespace dualblock::frame_detail
