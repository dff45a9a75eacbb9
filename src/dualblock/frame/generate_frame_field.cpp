// Frame field generation (docs/framefield.md, "Generation").
//
// Unknowns: one 9-vector q_v per vertex. Boundary constraint per vertex (boundary_constraints):
//   free   - interior: all 9 components are unknown;
//   normal - surface (and smooth/seam curve) vertex: q = o_v + B_v c with o_v = sqrt(7/12) D(R_n) e4,
//            B_v = D(R_n) [e0 e8] (orthonormal, 9x2), c in R^2: the frames with an axis along n are
//            exactly the points of this affine plane with |c|^2 = 5/12;
//   locked - sharp curve or corner vertex: q = D(R) h0, fixed.
// With P the embedding of the unknowns (free: I9, normal: B_v) and o the known part (o_v above on
// normal vertices, D(R)h0 on locked ones, 0 on free ones), every linear step solves
//   P^T (alpha M + beta L) P x = P^T r - P^T (alpha M + beta L) o,   q = P x + o,
// L the weighted graph Laplacian (per component; the normal bases couple the components), M the
// lumped mass. This is the exact constrained problem (the "coupled" variant): the normal vertices'
// angles are unknowns of the same solve as the interior, not Dirichlet data.
//   1. Initialisation: alpha = 0, beta = 1, r = 0: the minimiser of the Dirichlet energy
//      sum_edges w |q_i - q_j|^2 under the constraint; then every vertex is projected (free:
//      project_to_frame; normal: project_to_normal_frame; locked: kept).
//   2. MBO: alpha = 1, beta = tau, r = M q: one diffusion step of the current field, then the same
//      projections, warm-started from each vertex's previous rotation. The lowest-energy field is kept.
// The systems are solved by Jacobi-preconditioned CG (default: matrix-free, parallel, O(#V) memory)
// or by CHOLMOD (LinearSolver::cholmod: ordering once, one numeric factorisation per operator).
// Why CG by default: a scalar Kronecker-factor with Dirichlet boundary would not solve this coupled
// system, the coupled factor has far more fill (normal vertices glue the 9 components), and with the
// reference BLAS even the scalar #free x #free factor of a 900k-tet part takes ~15 s. The MBO operator
// M + tau L with tau ~ h^2 is well conditioned (CG: ~17 iterations from the warm start at the default
// tolerance); the Dirichlet solve needs O(mesh diameter in edges) iterations (77 for the 134k-tet S7
// part, 140 at 870k). The solver numbers the vertices in a Cuthill-McKee order (locality of the
// matrix-free products: about 1.6x faster at 900k tets than the mesh generator's numbering).
//
// Weights: uniform edges get w = 3V / sum_e |e|^2 in the operators (the value for which the uniform
// Laplacian's Dirichlet energy of a linear function matches the cotan one, so that tau means the same
// for both), weight 1 in the reported energy; cotan weights are the P1 stiffness (floored, see
// frame_laplacian.h). tau = tau_factor * (mean edge length)^2.
// Determinism: every per-vertex loop writes only its vertex, every sum is chunk-ordered, CHOLMOD runs
// serially: results do not depend on the thread count.
#include "dualblock/frame/generate_frame_field.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <numbers>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "dualblock/frame/frame_laplacian.h"

namespace dualblock {
namespace {

using frame_detail::ConstrainedSpace;
using frame_detail::ConstrainedSystem;
using frame_detail::DofKind;

constexpr std::size_t kChunk = 1024;
constexpr double kPi = std::numbers::pi;

Eigen::Vector3d to_eigen(const Vec3& p) { return {p[0], p[1], p[2]}; }

template <class F>
void parallel_vertices(std::size_t n, F&& f) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kChunk), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) f(v);
  });
}

// Chunk-ordered sum of f(i) for i < n: the same bits for any thread count.
template <class F>
double deterministic_sum(std::size_t n, F&& f) {
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<double> partial(chunks, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      double s = 0;
      for (std::size_t i = c * kChunk, end = std::min(n, (c + 1) * kChunk); i < end; ++i) s += f(i);
      partial[c] = s;
    }
  });
  double s = 0;
  for (double p : partial) s += p;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Boundary constraints

// A constraint with the normals it was made from (for the alignment metric).
struct ConstraintDetail {
  BoundaryConstraint constraint;
  std::array<Eigen::Vector3d, 3> used{};
  int num_used = 0;
};

// Boundary faces around each vertex, CSR.
struct VertexFaces {
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> faces;
};

VertexFaces vertex_faces(const TetMesh& mesh) {
  VertexFaces vf;
  const std::size_t nv = mesh.num_vertices();
  vf.offsets.assign(nv + 1, 0);
  for (std::size_t f = 0; f < mesh.num_boundary_faces(); ++f) {
    for (VertexId v : mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)))) ++vf.offsets[v.index() + 1];
  }
  for (std::size_t v = 0; v < nv; ++v) vf.offsets[v + 1] += vf.offsets[v];
  vf.faces.resize(vf.offsets[nv]);
  std::vector<std::uint32_t> fill(vf.offsets.begin(), vf.offsets.end() - 1);
  for (std::size_t f = 0; f < mesh.num_boundary_faces(); ++f) {
    for (VertexId v : mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)))) {
      vf.faces[fill[v.index()]++] = static_cast<std::uint32_t>(f);
    }
  }
  return vf;
}

ConstraintDetail normal_constraint(const Eigen::Vector3d& n, std::initializer_list<Eigen::Vector3d> used) {
  ConstraintDetail d;
  d.constraint.kind = BoundaryConstraint::Kind::normal;
  d.constraint.normal = n.normalized();
  for (const auto& u : used) d.used[d.num_used++] = u;
  return d;
}

ConstraintDetail locked_constraint(const Eigen::Matrix3d& r, std::initializer_list<Eigen::Vector3d> used) {
  ConstraintDetail d;
  d.constraint.kind = BoundaryConstraint::Kind::locked;
  d.constraint.locked = Eigen::Quaterniond(r).normalized();
  for (const auto& u : used) d.used[d.num_used++] = u;
  return d;
}

// Two surface normals at a vertex of a sharp curve. Lines at least 45 deg apart go to two axes, treated
// symmetrically (closest rotation to [n1, n2, t], t the curve tangent n1 x n2); closer lines (a
// knife edge) share one axis, their bisector, with a second axis along t; nearly parallel lines
// (below 3 deg, no reliable tangent) give a normal constraint along the bisector.
ConstraintDetail pair_constraint(const Eigen::Vector3d& n1, const Eigen::Vector3d& n2) {
  const double c = n1.dot(n2);
  const Eigen::Vector3d cr = n1.cross(n2);
  const double s = cr.norm();
  const Eigen::Vector3d bisector = (n1 + (c >= 0 ? 1.0 : -1.0) * n2).normalized();
  if (s < std::sin(3.0 * kPi / 180.0)) return normal_constraint(bisector, {n1, n2});
  const Eigen::Vector3d t = cr / s;
  Eigen::Matrix3d m;
  if (std::abs(c) <= std::sqrt(0.5)) {
    m.col(0) = n1;
    m.col(1) = n2;
    m.col(2) = t;
    return locked_constraint(closest_rotation(m), {n1, n2});
  }
  m.col(0) = bisector;
  m.col(1) = t;
  m.col(2) = bisector.cross(t);
  return locked_constraint(m, {n1, n2});
}

std::vector<ConstraintDetail> constraint_details(const TetMesh& mesh, const GeometryModel& geometry) {
  const std::size_t nv = mesh.num_vertices();
  std::vector<ConstraintDetail> out(nv);
  const VertexFaces vf = vertex_faces(mesh);
  const bool classified = geometry.vertex_classification.size() == nv;
  const bool surfaced = geometry.face_surface.size() == mesh.num_boundary_faces();
  std::vector<Eigen::Vector3d> face_normal(mesh.num_boundary_faces());
  std::vector<double> face_area(mesh.num_boundary_faces());
  for (std::size_t f = 0; f < face_normal.size(); ++f) {
    const BoundaryFaceId id(static_cast<std::uint32_t>(f));
    face_normal[f] = to_eigen(mesh.boundary_face_normal(id));
    face_area[f] = mesh.boundary_face_area(id);
  }

  parallel_vertices(nv, [&](std::size_t v) {
    const VertexId vid(static_cast<std::uint32_t>(v));
    Classification cls;
    if (classified) {
      cls = geometry.vertex_classification[v];
    } else {
      cls.dim = mesh.is_boundary_vertex(vid) ? 2 : 3;
    }
    const std::uint32_t fbegin = vf.offsets[v], fend = vf.offsets[v + 1];
    // A boundary vertex classified in the volume (an inconsistent classification) is still aligned.
    if (fbegin == fend) return;  // free (interior, or no boundary face to align with)

    enum class Mode { normal, pair, corner } mode = Mode::normal;
    if (cls.dim == 1 && cls.id < geometry.curves.size()) {
      if (geometry.curves[cls.id].kind == CurveKind::sharp) mode = Mode::pair;
    } else if (cls.dim == 0 && cls.id < geometry.vertices.size()) {
      const GeomVertex& g = geometry.vertices[cls.id];
      if (g.corner) {
        mode = Mode::corner;
      } else {
        for (CurveId c : g.curves) {
          if (c.index() < geometry.curves.size() && geometry.curves[c.index()].kind == CurveKind::sharp) mode = Mode::pair;
        }
      }
    }

    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double area = 0;
    for (std::uint32_t k = fbegin; k < fend; ++k) {
      sum += face_area[vf.faces[k]] * face_normal[vf.faces[k]];
      area += face_area[vf.faces[k]];
    }
    const auto all_faces_normal = [&]() -> ConstraintDetail {
      if (!(sum.norm() > 1e-9 * area)) return {};  // opposite faces cancel: nothing to align with
      const Eigen::Vector3d n = sum.normalized();
      return normal_constraint(n, {n});
    };
    if (mode == Mode::normal || !surfaced) {
      out[v] = all_faces_normal();
      return;
    }

    // Area-weighted normal per adjacent surface, in surface id order.
    std::vector<std::pair<std::uint32_t, Eigen::Vector3d>> groups;
    for (std::uint32_t k = fbegin; k < fend; ++k) {
      const std::uint32_t f = vf.faces[k];
      const std::uint32_t s = geometry.face_surface[f].value;
      auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == s; });
      if (it == groups.end()) {
        groups.emplace_back(s, Eigen::Vector3d::Zero());
        it = groups.end() - 1;
      }
      it->second += face_area[f] * face_normal[f];
    }
    std::sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Eigen::Vector3d> normals;
    for (const auto& g : groups) {
      if (g.second.norm() > 0) normals.push_back(g.second.normalized());
    }
    if (normals.size() < 2) {
      out[v] = all_faces_normal();
      return;
    }
    if (mode == Mode::corner && normals.size() >= 3) {
      // The most orthogonal triple; a nearly coplanar best triple falls back to the pair rule.
      double best = -1;
      std::array<std::size_t, 3> pick{};
      for (std::size_t a = 0; a < normals.size(); ++a)
        for (std::size_t b = a + 1; b < normals.size(); ++b)
          for (std::size_t c = b + 1; c < normals.size(); ++c) {
            const double d = std::abs(normals[a].dot(normals[b].cross(normals[c])));
            if (d > best + 1e-12) best = d, pick = {a, b, c};
          }
      if (best >= 0.2) {
        Eigen::Matrix3d m;
        m.col(0) = normals[pick[0]];
        m.col(1) = normals[pick[1]];
        m.col(2) = normals[pick[2]];
        if (m.determinant() < 0) m.col(2) = -m.col(2);  // axes are sign-free
        out[v] = locked_constraint(closest_rotation(m), {normals[pick[0]], normals[pick[1]], normals[pick[2]]});
        return;
      }
    }
    // The most orthogonal pair (as lines).
    double best = 2;
    std::array<std::size_t, 2> pick{0, 1};
    for (std::size_t a = 0; a < normals.size(); ++a)
      for (std::size_t b = a + 1; b < normals.size(); ++b) {
        const double d = std::abs(normals[a].dot(normals[b]));
        if (d < best - 1e-12) best = d, pick = {a, b};
      }
    out[v] = pair_constraint(normals[pick[0]], normals[pick[1]]);
  });
  return out;
}

// ---------------------------------------------------------------------------------------------
// Energy and alignment

double field_energy(const TetMesh& mesh, const std::vector<double>& w, const std::vector<SH9>& sh) {
  return deterministic_sum(mesh.num_edges(), [&](std::size_t e) {
    const auto ev = mesh.edge_vertices(EdgeId(static_cast<std::uint32_t>(e)));
    return w[e] * (sh[ev[0].index()] - sh[ev[1].index()]).squaredNorm();
  });
}

// Angle (radians) between n and the nearest axis of r.
double axis_angle(const Eigen::Matrix3d& r, const Eigen::Vector3d& n) {
  int best = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(r.col(k).dot(n)) > std::abs(r.col(best).dot(n))) best = k;
  }
  return std::atan2(r.col(best).cross(n).norm(), std::abs(r.col(best).dot(n)));
}

void measure_alignment(const std::vector<ConstraintDetail>& details, const FrameField& field, FrameFieldMetrics& m) {
  const std::size_t n = std::min(details.size(), field.size());
  double max_angle = 0, sum = 0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (details[v].num_used == 0) continue;
    const Eigen::Matrix3d r = field.rotations[v].toRotationMatrix();
    for (int k = 0; k < details[v].num_used; ++k) {
      const double a = axis_angle(r, details[v].used[k]);
      max_angle = std::max(max_angle, a);
      sum += a;
      ++count;
    }
  }
  m.alignment_deg_max = max_angle * 180.0 / kPi;
  m.alignment_deg_mean = count > 0 ? sum / static_cast<double>(count) * 180.0 / kPi : 0.0;
}

FrameFieldMetrics measure_with(const TetMesh& mesh, const std::vector<ConstraintDetail>& details,
                               const std::vector<double>& report_weights, const FrameField& field) {
  FrameFieldMetrics m;
  m.energy = field_energy(mesh, report_weights, field.sh);
  m.energy_per_edge = mesh.num_edges() > 0 ? m.energy / static_cast<double>(mesh.num_edges()) : 0.0;
  measure_alignment(details, field, m);
  return m;
}

// ---------------------------------------------------------------------------------------------
// Generation

SH9 unit_sh(int i) {
  SH9 e = SH9::Zero();
  e[i] = 1;
  return e;
}

// Everything the solves see is numbered in `order` (solver index i <-> mesh vertex order[i]) for
// memory locality; the field itself stays in mesh order.
struct Problem {
  std::vector<std::uint32_t> order;       // #V: solver index -> mesh vertex
  ConstrainedSpace space;
  std::vector<SH9> known;                 // o: the known part of every vertex's 9-vector
  std::vector<Eigen::Vector3d> normal;    // #V, for normal vertices
  std::vector<Eigen::Quaterniond> fixed_rotation;  // #V, for locked (and isolated) vertices
};

// Every vertex used by an edge must be linked to some constrained vertex, or the Dirichlet problem
// is singular. Returns the first vertex of an unconstrained component, if any.
std::optional<std::size_t> unconstrained_component(const TetMesh& mesh, const std::vector<ConstraintDetail>& details) {
  const std::size_t nv = mesh.num_vertices();
  std::vector<std::uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t e = 0; e < mesh.num_edges(); ++e) {
    const auto ev = mesh.edge_vertices(EdgeId(static_cast<std::uint32_t>(e)));
    const std::uint32_t a = find(ev[0].value), b = find(ev[1].value);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<std::uint8_t> constrained(nv, 0);
  const auto is_free = [&](std::size_t v) {
    return details[v].constraint.kind == BoundaryConstraint::Kind::free &&
           !mesh.vertex_edges(VertexId(static_cast<std::uint32_t>(v))).empty();
  };
  for (std::size_t v = 0; v < nv; ++v) {
    if (!is_free(v)) constrained[find(static_cast<std::uint32_t>(v))] = 1;
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (is_free(v) && !constrained[find(static_cast<std::uint32_t>(v))]) return v;
  }
  return std::nullopt;
}

Problem make_problem(const TetMesh& mesh, const std::vector<ConstraintDetail>& details) {
  const std::size_t nv = mesh.num_vertices();
  Problem p;
  p.order = frame_detail::locality_order(mesh);
  p.space.kind.assign(nv, DofKind::free);
  p.space.normal_index.assign(nv, 0);
  p.known.assign(nv, SH9::Zero());
  p.normal.assign(nv, Eigen::Vector3d::Zero());
  p.fixed_rotation.assign(nv, Eigen::Quaterniond::Identity());
  const double s7 = std::sqrt(7.0 / 12.0);
  for (std::size_t v = 0; v < nv; ++v) {  // v: solver index
    const std::uint32_t mv = p.order[v];
    const BoundaryConstraint& c = details[mv].constraint;
    if (mesh.vertex_edges(VertexId(mv)).empty()) {
      p.space.kind[v] = DofKind::fixed;  // unreferenced vertex: identity, outside every system
      continue;
    }
    if (c.kind == BoundaryConstraint::Kind::locked) {
      p.space.kind[v] = DofKind::fixed;
      p.fixed_rotation[v] = c.locked;
      p.known[v] = sh_of_rotation(c.locked.toRotationMatrix());
    } else if (c.kind == BoundaryConstraint::Kind::normal) {
      const Eigen::Matrix3d rn = rotation_to_normal(c.normal);
      p.space.kind[v] = DofKind::normal;
      p.space.normal_index[v] = static_cast<std::uint32_t>(p.space.normal_basis.size());
      p.space.normal_basis.push_back({sh_rotate(rn, unit_sh(0)), sh_rotate(rn, unit_sh(8))});
      p.known[v] = s7 * sh_rotate(rn, unit_sh(4));
      p.normal[v] = c.normal;
    }
  }
  return p;
}

// Projects q (solver order) onto the frame sets into `field` (mesh order); `warm` (optional, mesh
// order) seeds the free vertices.
void project_field(const Problem& p, const std::vector<SH9>& q, const std::vector<Eigen::Quaterniond>* warm, FrameField& field) {
  parallel_vertices(q.size(), [&](std::size_t i) {
    const std::uint32_t v = p.order[i];
    switch (p.space.kind[i]) {
      case DofKind::free: {
        const ProjectedFrame f = project_to_frame(q[i], warm ? &(*warm)[v] : nullptr);
        field.rotations[v] = f.rotation;
        field.sh[v] = f.sh;
        break;
      }
      case DofKind::normal: {
        const ProjectedFrame f = project_to_normal_frame(q[i], p.normal[i]);
        field.rotations[v] = f.rotation;
        field.sh[v] = f.sh;
        break;
      }
      case DofKind::fixed:
        field.rotations[v] = p.fixed_rotation[i];
        field.sh[v] = p.known[i].squaredNorm() > 0 ? p.known[i] : sh_reference();  // isolated: identity
        break;
    }
  });
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

Expected<FrameFieldResult> generate(const TetMesh& mesh, const GeometryModel& geometry, const FrameFieldOptions& options,
                                    const Callbacks& callbacks) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t nv = mesh.num_vertices();
  if (nv == 0 || mesh.num_tets() == 0) return input_error("frame field: the mesh is empty");
  if (geometry.vertex_classification.size() != nv) {
    return input_error(fmt::format("frame field: the geometry classifies {} vertices, the mesh has {}",
                                   geometry.vertex_classification.size(), nv));
  }
  if (geometry.face_surface.size() != mesh.num_boundary_faces()) {
    return input_error(fmt::format("frame field: the geometry gives surfaces for {} boundary faces, the mesh has {}",
                                   geometry.face_surface.size(), mesh.num_boundary_faces()));
  }
  if (options.max_iterations < 0 || !(options.tau_factor > 0) || !(options.tolerance >= 0) ||
      !(options.solver_tolerance > 0) || options.solver_max_iterations < 1) {
    return Error{ErrorKind::usage, "frame field: invalid options (need max_iterations >= 0, tau_factor > 0, "
                                   "tolerance >= 0, solver_tolerance > 0, solver_max_iterations >= 1)"};
  }
  callbacks.report_progress("frame", 0.0);

  const std::vector<ConstraintDetail> details = constraint_details(mesh, geometry);
  if (const auto v = unconstrained_component(mesh, details)) {
    return input_error(fmt::format("frame field: vertex {} lies in a part of the mesh without any boundary constraint "
                                   "(no vertex of it is classified on a surface, curve or corner)",
                                   *v));
  }

  // Operators.
  std::vector<double> weights = frame_detail::edge_weights(mesh, options.weights);
  const std::vector<double> report_weights = weights;
  double length_sum = 0, length2_sum = 0;
  for (std::size_t e = 0; e < mesh.num_edges(); ++e) {
    const auto ev = mesh.edge_vertices(EdgeId(static_cast<std::uint32_t>(e)));
    const double l = norm(mesh.point(ev[0]) - mesh.point(ev[1]));
    length_sum += l;
    length2_sum += l * l;
  }
  const double mean_length = length_sum / static_cast<double>(std::max<std::size_t>(mesh.num_edges(), 1));
  if (options.weights == EdgeWeights::uniform && length2_sum > 0) {
    const double scale = 3.0 * mesh.total_volume() / length2_sum;
    for (double& w : weights) w *= scale;
  }
  const Problem problem = make_problem(mesh, details);
  const frame_detail::VertexGraph graph = frame_detail::vertex_graph(mesh, weights, problem.order);
  std::vector<double> mass(nv);
  {
    const std::vector<double> mesh_mass = frame_detail::lumped_mass(mesh);
    for (std::size_t i = 0; i < nv; ++i) mass[i] = mesh_mass[problem.order[i]];
  }
  const double tau = options.tau_factor * mean_length * mean_length;

  ConstrainedSystem system(graph, mass, problem.space, options.solver);
  FrameFieldResult result;
  FrameField& field = result.field;
  field.source = "generated";
  field.rotations.assign(nv, Eigen::Quaterniond::Identity());
  field.sh.assign(nv, sh_reference());

  // 1. Initialisation: the constrained Dirichlet minimiser, projected.
  const double setup_seconds = seconds_since(start);
  if (Status s = system.set_operator(0.0, 1.0); !s) return s.error();
  std::vector<SH9> rhs, x(nv, SH9::Zero()), q(nv);
  system.apply(problem.known, rhs, 0.0, 1.0);
  for (SH9& r : rhs) r = -r;
  auto solved = system.solve(rhs, x, options.solver_tolerance, options.solver_max_iterations);
  if (!solved) return solved.error();
  if (!solved->converged) {
    callbacks.message(LogLevel::warning, fmt::format("frame field: the initial solve stopped after {} CG iterations at "
                                                     "relative residual {:.3g}",
                                                     solved->iterations, solved->residual));
  }
  result.metrics.init_solver_iterations = solved->iterations;
  parallel_vertices(nv, [&](std::size_t v) { q[v] = x[v] + problem.known[v]; });
  const double solve_seconds = seconds_since(start) - setup_seconds;
  project_field(problem, q, nullptr, field);
  double energy = field_energy(mesh, report_weights, field.sh);
  result.energy_history.push_back(energy);
  result.metrics.init_seconds = seconds_since(start);
  callbacks.message(LogLevel::debug, fmt::format("frame field: setup {:.3f} s, initial solve {:.3f} s, projection {:.3f} s",
                                                 setup_seconds, solve_seconds,
                                                 result.metrics.init_seconds - setup_seconds - solve_seconds));
  callbacks.message(LogLevel::info, fmt::format("frame field: initialisation ({} CG iterations) energy {:.9g}",
                                                solved->iterations, energy));

  // 2. MBO.
  FrameField best = field;
  double best_energy = energy;
  int since_best = 0;
  int iterations = 0;
  if (options.max_iterations > 0) {
    if (Status s = system.set_operator(1.0, tau); !s) return s.error();
  }
  std::vector<SH9> known_term;  // P^T (M + tau L) o, constant
  if (options.max_iterations > 0) system.apply(problem.known, known_term, 1.0, tau);
  const double energy_floor = 1e-24 * static_cast<double>(mesh.num_edges());
  for (int k = 1; k <= options.max_iterations; ++k) {
    // rhs = P^T M q - P^T (M + tau L) o; warm start x = the unknown part of q.
    parallel_vertices(nv, [&](std::size_t v) {
      const SH9& current = field.sh[problem.order[v]];
      switch (problem.space.kind[v]) {
        case DofKind::free:
          rhs[v] = mass[v] * current - known_term[v];
          x[v] = current;
          break;
        case DofKind::normal: {
          const auto& b = problem.space.normal_basis[problem.space.normal_index[v]];
          x[v] = b[0] * b[0].dot(current) + b[1] * b[1].dot(current);
          rhs[v] = mass[v] * x[v] - known_term[v];
          break;
        }
        case DofKind::fixed:
          rhs[v].setZero();
          x[v].setZero();
          break;
      }
    });
    solved = system.solve(rhs, x, options.solver_tolerance, options.solver_max_iterations);
    if (!solved) return solved.error();
    result.metrics.mbo_solver_iterations += solved->iterations;
    parallel_vertices(nv, [&](std::size_t v) { q[v] = x[v] + problem.known[v]; });
    const std::vector<Eigen::Quaterniond> previous = field.rotations;
    project_field(problem, q, &previous, field);
    const double next = field_energy(mesh, report_weights, field.sh);
    result.energy_history.push_back(next);
    iterations = k;
    callbacks.message(LogLevel::info, fmt::format("iteration {} energy {:.9g}", k, next));
    callbacks.report_progress("frame", static_cast<double>(k) / options.max_iterations);
    if (next < best_energy) {
      best_energy = next;
      best = field;
      since_best = 0;
    } else {
      ++since_best;
    }
    const bool converged = std::abs(next - energy) <= options.tolerance * energy || next <= energy_floor;
    energy = next;
    if (converged || (options.patience > 0 && since_best >= options.patience)) break;
  }

  result.field = std::move(best);
  FrameFieldMetrics metrics = measure_with(mesh, details, report_weights, result.field);
  metrics.iterations = iterations;
  metrics.init_solver_iterations = result.metrics.init_solver_iterations;
  metrics.mbo_solver_iterations = result.metrics.mbo_solver_iterations;
  metrics.init_seconds = result.metrics.init_seconds;
  metrics.seconds = seconds_since(start);
  result.metrics = metrics;
  callbacks.report_progress("frame", 1.0);
  return result;
}

}  // namespace

std::vector<BoundaryConstraint> boundary_constraints(const TetMesh& mesh, const GeometryModel& geometry) {
  const std::vector<ConstraintDetail> details = constraint_details(mesh, geometry);
  std::vector<BoundaryConstraint> out(details.size());
  for (std::size_t v = 0; v < details.size(); ++v) out[v] = details[v].constraint;
  return out;
}

Expected<FrameFieldResult> generate_frame_field(const TetMesh& mesh, const GeometryModel& geometry,
                                                const FrameFieldOptions& options, const Callbacks& callbacks) {
  std::optional<Expected<FrameFieldResult>> out;
  if (options.threads > 0) {
    // No more threads than TBB can run (asking for more makes TBB print a warning).
    tbb::task_arena arena(std::min(options.threads, tbb::info::default_concurrency()));
    arena.execute([&] { out.emplace(generate(mesh, geometry, options, callbacks)); });
  } else {
    out.emplace(generate(mesh, geometry, options, callbacks));
  }
  return std::move(*out);
}

FrameFieldMetrics measure_frame_field(const TetMesh& mesh, const GeometryModel& geometry, const FrameField& field,
                                      EdgeWeights weights) {
  if (field.size() != mesh.num_vertices() || field.sh.size() != mesh.num_vertices()) {
    FrameFieldMetrics m;  // a field of another mesh: nothing meaningful to measure
    m.energy = m.energy_per_edge = m.alignment_deg_max = m.alignment_deg_mean = std::nan("");
    return m;
  }
  return measure_with(mesh, constraint_details(mesh, geometry), frame_detail::edge_weights(mesh, weights), field);
}

Expected<FrameField> frame_field_from_axes(const std::vector<std::array<Vec3, 3>>& axes, double* max_deviation_deg) {
  FrameField field;
  field.source = "file";
  field.rotations.resize(axes.size());
  field.sh.resize(axes.size());
  double worst = 0;
  for (std::size_t v = 0; v < axes.size(); ++v) {
    Eigen::Matrix3d m;
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = to_eigen(axes[v][k]);
      const double n = a.norm();
      if (!std::isfinite(n) || !(n > 1e-12)) {
        ok = false;
        break;
      }
      m.col(k) = a / n;
    }
    // Normalised columns with |det| this small are (nearly) coplanar: no frame to recover.
    if (ok && !(std::abs(m.determinant()) > 1e-6)) ok = false;
    if (!ok) {
      return input_error(fmt::format("frame axes of vertex {}: degenerate (a zero, NaN or infinite axis, or coplanar axes)", v));
    }
    if (m.determinant() < 0) m.col(2) = -m.col(2);  // a left-handed triple: axes are sign-free
    double deviation = 0;
    const Eigen::Matrix3d r = closest_rotation(m, &deviation);
    worst = std::max(worst, deviation);
    field.rotations[v] = Eigen::Quaterniond(r).normalized();
    field.sh[v] = sh_of_rotation(field.rotations[v].toRotationMatrix());
  }
  if (max_deviation_deg) *max_deviation_deg = worst * 180.0 / kPi;
  return field;
}

}  // namespace dualblock
