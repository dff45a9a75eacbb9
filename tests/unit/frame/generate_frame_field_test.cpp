// Frame field generation: boundary constraints, the constrained solves, MBO, metrics, file axes.
#include "dualblock/frame/generate_frame_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "dualblock/frame/frame_laplacian.h"
#include "dualblock/geometry/feature_detection.h"
#include "dualblock/geometry/topology_from_labels.h"
#include "dualblock/io/load_model.h"
#include "support/fixtures.h"
#include "support/temp_dir.h"

namespace dualblock {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Part {
  TetMesh mesh;
  GeometryModel geometry;
};

Part make_part(fixtures::TetFixture fixture) {
  Part p;
  p.mesh = fixtures::make_mesh(std::move(fixture));
  auto geometry = build_topology_from_face_labels(p.mesh, detect_surface_labels(p.mesh));
  if (!geometry.ok()) throw std::runtime_error(geometry.error().message);
  p.geometry = std::move(*geometry);
  return p;
}

const Vec3 kAxis = {1, 2, 3};
constexpr double kAngle = 0.7;

Eigen::Quaterniond cube_rotation() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(kAngle, Eigen::Vector3d(kAxis[0], kAxis[1], kAxis[2]).normalized()));
}

// The grid cube sheared into a parallelepiped (dihedral angles 68 and 112 degrees at some edges):
// the boundary normals cannot all be frame axes, so the field has a nonzero energy.
fixtures::TetFixture parallelepiped(int n) {
  fixtures::TetFixture f = fixtures::grid_cube(n);
  for (Vec3& p : f.points) p = {p[0] + 0.4 * p[1] + 0.2 * p[2], p[1] + 0.3 * p[2], p[2]};
  return f;
}

fixtures::TetFixture rotated(fixtures::TetFixture f, const Eigen::Matrix3d& r) {
  for (Vec3& p : f.points) {
    const Eigen::Vector3d q = r * Eigen::Vector3d(p[0], p[1], p[2]);
    p = {q[0], q[1], q[2]};
  }
  return f;
}

FrameFieldResult generate_or_fail(const Part& part, const FrameFieldOptions& options = {}, const Callbacks& callbacks = {}) {
  auto result = generate_frame_field(part.mesh, part.geometry, options, callbacks);
  if (!result.ok()) throw std::runtime_error(result.error().message);
  return std::move(*result);
}

double max_angle_to(const FrameField& field, const Eigen::Quaterniond& reference) {
  double worst = 0;
  for (std::size_t v = 0; v < field.size(); ++v) worst = std::max(worst, frame_angle(field.rotations[v], reference));
  return worst;
}

// ---------------------------------------------------------------------------------------------

TEST(GenerateBoundaryConstraints, RotatedCubeCornersAndEdgesLockedFacesNormal) {
  const int n = 6;
  const Part part = make_part(fixtures::grid_cube(n, kAxis, kAngle));
  const auto constraints = boundary_constraints(part.mesh, part.geometry);
  ASSERT_EQ(constraints.size(), part.mesh.num_vertices());
  const Eigen::Quaterniond cube = cube_rotation();
  const Eigen::Matrix3d r = cube.toRotationMatrix();
  std::array<std::size_t, 4> counts{};
  std::size_t locked = 0, normal = 0, free = 0;
  for (std::size_t v = 0; v < constraints.size(); ++v) {
    const auto& c = constraints[v];
    const int dim = part.geometry.vertex_classification[v].dim;
    ++counts[dim];
    if (dim <= 1) {
      ASSERT_EQ(c.kind, BoundaryConstraint::Kind::locked) << "vertex " << v;
      EXPECT_LT(frame_angle(c.locked, cube), 1e-9) << "vertex " << v;
      ++locked;
    } else if (dim == 2) {
      ASSERT_EQ(c.kind, BoundaryConstraint::Kind::normal) << "vertex " << v;
      // The normal is one of the rotated cube's axes, pointing out of the cube.
      double best = 0;
      for (int k = 0; k < 3; ++k) best = std::max(best, std::abs(c.normal.dot(r.col(k))));
      EXPECT_NEAR(best, 1.0, 1e-12);
      const Vec3 p = part.mesh.point(VertexId(static_cast<std::uint32_t>(v)));
      EXPECT_GT(c.normal.dot(Eigen::Vector3d(p[0] - 0.5, p[1] - 0.5, p[2] - 0.5)), 0.49);
      ++normal;
    } else {
      EXPECT_EQ(c.kind, BoundaryConstraint::Kind::free);
      ++free;
    }
  }
  EXPECT_EQ(counts[0], 8u);
  EXPECT_EQ(counts[1], 12u * (n - 1));
  EXPECT_EQ(counts[2], 6u * (n - 1) * (n - 1));
  EXPECT_EQ(free, std::size_t((n - 1) * (n - 1) * (n - 1)));
  EXPECT_EQ(locked, 8u + 12u * (n - 1));
  EXPECT_EQ(normal, 6u * (n - 1) * (n - 1));
  // Corners are flagged as such by the topology.
  std::size_t corners = 0;
  for (const auto& g : part.geometry.vertices) corners += g.corner ? 1 : 0;
  EXPECT_EQ(corners, 8u);
}

TEST(GenerateBoundaryConstraints, SheetEdgeLockedSymmetricallyBetweenItsNormals) {
  // At a 68 degree edge of the parallelepiped the locked frame is the closest rotation to
  // [n1, n2, n1 x n2]: both normals are off their axes by the same angle, (90 - 68) / 2 = 11 deg.
  const Part part = make_part(parallelepiped(4));
  const auto constraints = boundary_constraints(part.mesh, part.geometry);
  bool found = false;
  for (std::size_t v = 0; v < constraints.size() && !found; ++v) {
    if (part.geometry.vertex_classification[v].dim != 1) continue;
    ASSERT_EQ(constraints[v].kind, BoundaryConstraint::Kind::locked);
    // The normals of the two surfaces at v.
    std::vector<Eigen::Vector3d> normals;
    for (std::size_t f = 0; f < part.mesh.num_boundary_faces(); ++f) {
      const auto fv = part.mesh.boundary_face_vertices(BoundaryFaceId(static_cast<std::uint32_t>(f)));
      if (std::find(fv.begin(), fv.end(), VertexId(static_cast<std::uint32_t>(v))) == fv.end()) continue;
      const Vec3 n = part.mesh.boundary_face_normal(BoundaryFaceId(static_cast<std::uint32_t>(f)));
      const Eigen::Vector3d e(n[0], n[1], n[2]);
      if (std::none_of(normals.begin(), normals.end(), [&](const Eigen::Vector3d& x) { return (x - e).norm() < 1e-9; }))
        normals.push_back(e);
    }
    ASSERT_EQ(normals.size(), 2u);
    const double dihedral = std::acos(std::abs(normals[0].dot(normals[1])));
    if (std::abs(dihedral - 90 * kDeg) < 1 * kDeg) continue;  // a right-angled edge: exact
    const Eigen::Matrix3d r = constraints[v].locked.toRotationMatrix();
    std::array<double, 2> off{};
    for (int i = 0; i < 2; ++i) {
      double best = 0;
      for (int k = 0; k < 3; ++k) best = std::max(best, std::abs(r.col(k).dot(normals[i])));
      off[i] = std::acos(std::min(1.0, best));
    }
    EXPECT_NEAR(off[0], off[1], 1e-9);
    EXPECT_NEAR(off[0] + off[1], 90 * kDeg - dihedral, 1e-9);
    found = true;
  }
  EXPECT_TRUE(found);
}

// ---------------------------------------------------------------------------------------------

TEST(GenerateFrameField, RotatedGridCubeGivesTheCubeFrameEverywhere) {
  const Eigen::Quaterniond cube = cube_rotation();
  for (int n : {6, 8}) {
    for (LinearSolver solver : {LinearSolver::conjugate_gradient, LinearSolver::cholmod}) {
      SCOPED_TRACE("n = " + std::to_string(n) + (solver == LinearSolver::cholmod ? " cholmod" : " cg"));
      const Part part = make_part(fixtures::grid_cube(n, kAxis, kAngle));
      FrameFieldOptions options;
      options.solver = solver;
      const FrameFieldResult r = generate_or_fail(part, options);
      ASSERT_EQ(r.field.size(), part.mesh.num_vertices());
      EXPECT_EQ(r.field.source, "generated");
      EXPECT_LT(max_angle_to(r.field, cube), 1e-4 * kDeg);  // the brief asks < 1 deg
      EXPECT_LT(r.metrics.alignment_deg_max, 0.01);
      EXPECT_LT(r.metrics.alignment_deg_mean, r.metrics.alignment_deg_max + 1e-15);
      EXPECT_LT(r.metrics.energy_per_edge, 1e-6);
      EXPECT_GE(r.metrics.iterations, 1);
      EXPECT_LE(r.metrics.iterations, 3);
      // sh and rotations agree.
      for (std::size_t v = 0; v < r.field.size(); ++v) {
        ASSERT_LT((r.field.sh[v] - sh_of_rotation(r.field.rotations[v].toRotationMatrix())).norm(), 1e-12);
      }
    }
  }
}

TEST(GenerateFrameField, CotanWeightsGiveTheCubeFrameToo) {
  const Part part = make_part(fixtures::grid_cube(6, kAxis, kAngle));
  FrameFieldOptions options;
  options.weights = EdgeWeights::cotan;
  const FrameFieldResult r = generate_or_fail(part, options);
  EXPECT_LT(max_angle_to(r.field, cube_rotation()), 1e-4 * kDeg);
  EXPECT_LT(r.metrics.alignment_deg_max, 0.01);
  EXPECT_LT(r.metrics.energy_per_edge, 1e-6);
}

TEST(GenerateFrameField, ConjugateGradientsAndCholmodAgree) {
  const Part part = make_part(parallelepiped(6));
  FrameFieldOptions options;
  options.solver = LinearSolver::conjugate_gradient;
  const FrameFieldResult cg = generate_or_fail(part, options);
  options.solver = LinearSolver::cholmod;
  const FrameFieldResult ch = generate_or_fail(part, options);
  EXPECT_GT(cg.metrics.energy_per_edge, 1e-4);  // a genuinely non-trivial field
  EXPECT_GT(cg.metrics.init_solver_iterations, 0);
  EXPECT_EQ(ch.metrics.init_solver_iterations, 0);
  ASSERT_EQ(cg.energy_history.size(), ch.energy_history.size());
  for (std::size_t k = 0; k < cg.energy_history.size(); ++k) {
    EXPECT_NEAR(cg.energy_history[k], ch.energy_history[k], 1e-6 * ch.energy_history[k]) << "k = " << k;
  }
  for (std::size_t v = 0; v < cg.field.size(); ++v) {
    ASSERT_LT(frame_angle(cg.field.rotations[v], ch.field.rotations[v]), 1e-3 * kDeg) << "vertex " << v;
  }
}

TEST(GenerateFrameField, RotatingThePartRotatesTheField) {
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  const Eigen::Quaterniond qr = Eigen::Quaterniond(nd(rng), nd(rng), nd(rng), nd(rng)).normalized();
  const Eigen::Matrix3d r = qr.toRotationMatrix();
  const Part part = make_part(parallelepiped(6));
  const Part turned = make_part(rotated(parallelepiped(6), r));
  const FrameFieldResult a = generate_or_fail(part);
  const FrameFieldResult b = generate_or_fail(turned);
  EXPECT_GT(a.metrics.energy_per_edge, 1e-4);
  EXPECT_NEAR(b.metrics.energy, a.metrics.energy, 1e-6 * a.metrics.energy);
  EXPECT_EQ(a.metrics.iterations, b.metrics.iterations);
  EXPECT_NEAR(b.metrics.alignment_deg_max, a.metrics.alignment_deg_max, 1e-6);
  ASSERT_EQ(a.field.size(), b.field.size());
  for (std::size_t v = 0; v < a.field.size(); ++v) {
    ASSERT_LT(frame_angle(qr * a.field.rotations[v], b.field.rotations[v]), 1e-3 * kDeg) << "vertex " << v;
  }
}

TEST(GenerateFrameField, SameResultForAnyThreadCount) {
  const Part part = make_part(parallelepiped(8));
  FrameFieldOptions options;
  options.threads = 1;
  const FrameFieldResult one = generate_or_fail(part, options);
  options.threads = 3;
  const FrameFieldResult three = generate_or_fail(part, options);
  EXPECT_EQ(one.energy_history, three.energy_history);
  ASSERT_EQ(one.field.size(), three.field.size());
  for (std::size_t v = 0; v < one.field.size(); ++v) {
    ASSERT_EQ(one.field.sh[v], three.field.sh[v]) << "vertex " << v;
    ASSERT_EQ(one.field.rotations[v].coeffs(), three.field.rotations[v].coeffs()) << "vertex " << v;
  }
}

TEST(GenerateFrameField, KeepsTheLowestEnergyFieldAndReportsIt) {
  const Part part = make_part(parallelepiped(6));
  const FrameFieldResult r = generate_or_fail(part);
  ASSERT_EQ(r.energy_history.size(), std::size_t(r.metrics.iterations) + 1);
  const double lowest = *std::min_element(r.energy_history.begin(), r.energy_history.end());
  EXPECT_EQ(r.metrics.energy, lowest);
  // MBO improves on the projected initialisation.
  EXPECT_LT(lowest, r.energy_history.front());
  // The reported metrics are those of the returned field.
  const FrameFieldMetrics m = measure_frame_field(part.mesh, part.geometry, r.field);
  EXPECT_EQ(m.energy, r.metrics.energy);
  EXPECT_DOUBLE_EQ(m.energy_per_edge, r.metrics.energy / static_cast<double>(part.mesh.num_edges()));
  EXPECT_EQ(m.alignment_deg_max, r.metrics.alignment_deg_max);
  // Stopped by the tolerance or by patience, before the cap.
  EXPECT_LT(r.metrics.iterations, FrameFieldOptions{}.max_iterations);
  // The surface-normal vertices are exactly aligned; only the non-right edges and corners are not.
  const auto constraints = boundary_constraints(part.mesh, part.geometry);
  for (std::size_t v = 0; v < constraints.size(); ++v) {
    if (constraints[v].kind != BoundaryConstraint::Kind::normal) continue;
    const Eigen::Matrix3d rot = r.field.rotations[v].toRotationMatrix();
    double best = 0;
    for (int k = 0; k < 3; ++k) best = std::max(best, std::abs(rot.col(k).dot(constraints[v].normal)));
    ASSERT_NEAR(best, 1.0, 1e-12) << "vertex " << v;
  }
}

TEST(GenerateFrameField, MaxIterationsZeroReturnsTheProjectedInitialisation) {
  const Part part = make_part(parallelepiped(4));
  FrameFieldOptions options;
  options.max_iterations = 0;
  const FrameFieldResult r = generate_or_fail(part, options);
  EXPECT_EQ(r.metrics.iterations, 0);
  ASSERT_EQ(r.energy_history.size(), 1u);
  EXPECT_EQ(r.metrics.energy, r.energy_history[0]);
}

TEST(GenerateFrameField, ReportsProgressAndEnergyMessages) {
  const Part part = make_part(parallelepiped(4));
  std::vector<double> fractions;
  std::vector<std::string> messages;
  Callbacks callbacks;
  callbacks.progress = [&](const std::string& step, double f) {
    EXPECT_EQ(step, "frame");
    fractions.push_back(f);
  };
  callbacks.log = [&](LogLevel level, const std::string& m) {
    if (level != LogLevel::debug) messages.push_back(m);
  };
  const FrameFieldResult r = generate_or_fail(part, {}, callbacks);
  ASSERT_GE(fractions.size(), 2u);
  EXPECT_EQ(fractions.front(), 0.0);
  EXPECT_EQ(fractions.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_EQ(fractions.size(), std::size_t(r.metrics.iterations) + 2);
  ASSERT_EQ(messages.size(), std::size_t(r.metrics.iterations) + 1);
  EXPECT_NE(messages[1].find("iteration 1 energy "), std::string::npos) << messages[1];
}

TEST(GenerateFrameField, ErrorsAreValues) {
  // Empty mesh.
  EXPECT_FALSE(generate_frame_field(TetMesh{}, GeometryModel{}).ok());
  const Part part = make_part(fixtures::grid_cube(3));
  // Classification of another mesh.
  GeometryModel wrong = part.geometry;
  wrong.vertex_classification.pop_back();
  auto r = generate_frame_field(part.mesh, wrong);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::input);
  // Nothing classified on the boundary: the boundary faces still give every boundary vertex a
  // normal constraint (a boundary vertex classified in the volume is aligned, not left free).
  for (LinearSolver solver : {LinearSolver::conjugate_gradient, LinearSolver::cholmod}) {
    GeometryModel interior = part.geometry;
    for (auto& c : interior.vertex_classification) c = Classification{3, 0};
    interior.face_surface.assign(part.mesh.num_boundary_faces(), SurfaceId(0));
    FrameFieldOptions options;
    options.solver = solver;
    auto ok = generate_frame_field(part.mesh, interior, options);
    EXPECT_TRUE(ok.ok());
  }
  // Bad options.
  FrameFieldOptions bad;
  bad.tau_factor = 0;
  auto b = generate_frame_field(part.mesh, part.geometry, bad);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().kind, ErrorKind::usage);
}

TEST(GenerateFrameField, TwoSeparateCubesEachGetTheirField) {
  fixtures::TetFixture f = fixtures::grid_cube(3);
  const std::size_t offset = f.points.size();
  const fixtures::TetFixture g = fixtures::grid_cube(3);
  for (Vec3 p : g.points) f.points.push_back({p[0] + 3, p[1], p[2]});
  const auto o = static_cast<std::uint32_t>(offset);
  for (auto t : g.tets) f.tets.push_back({t[0] + o, t[1] + o, t[2] + o, t[3] + o});
  const Part part = make_part(f);
  const FrameFieldResult both = generate_or_fail(part);
  EXPECT_LT(max_angle_to(both.field, Eigen::Quaterniond::Identity()), 1e-4 * kDeg);
}

// ---------------------------------------------------------------------------------------------

TEST(GenerateFrameFieldFromAxes, PerturbedAxesAreReorthonormalised) {
  std::mt19937 rng(3);
  std::normal_distribution<double> nd;
  std::vector<std::array<Vec3, 3>> axes;
  std::vector<Eigen::Quaterniond> truth;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(nd(rng), nd(rng), nd(rng), nd(rng)).normalized();
    truth.push_back(q);
    const Eigen::Matrix3d r = q.toRotationMatrix();
    std::array<Vec3, 3> a;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d c = r.col(k) + 0.005 * Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
      c *= 1.0 + 0.5 * k;  // scale does not matter
      a[k] = {c[0], c[1], c[2]};
    }
    if (i % 5 == 0) std::swap(a[0], a[1]);  // left-handed: an axis sign flips, same frame
    axes.push_back(a);
  }
  double deviation = -1;
  auto field = frame_field_from_axes(axes, &deviation);
  ASSERT_TRUE(field.ok()) << field.error().message;
  EXPECT_EQ(field->source, "file");
  ASSERT_EQ(field->size(), axes.size());
  EXPECT_GT(deviation, 0.01);
  EXPECT_LT(deviation, 3.0);
  for (std::size_t v = 0; v < axes.size(); ++v) {
    EXPECT_LT(frame_angle(field->rotations[v], truth[v]), 2.0 * kDeg);
    EXPECT_NEAR(field->rotations[v].norm(), 1.0, 1e-12);
    EXPECT_LT((field->sh[v] - sh_of_rotation(field->rotations[v].toRotationMatrix())).norm(), 1e-12);
  }
  // Exact axes: no deviation, the same frame.
  std::vector<std::array<Vec3, 3>> exact(1);
  const Eigen::Matrix3d r = truth[0].toRotationMatrix();
  for (int k = 0; k < 3; ++k) exact[0][k] = {r(0, k), r(1, k), r(2, k)};
  auto e = frame_field_from_axes(exact, &deviation);
  ASSERT_TRUE(e.ok());
  EXPECT_LT(deviation, 1e-6);
  EXPECT_LT(frame_angle(e->rotations[0], truth[0]), 1e-9);
}

TEST(GenerateFrameFieldFromAxes, DegenerateAxesNameTheVertex) {
  std::vector<std::array<Vec3, 3>> axes(5, {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}});
  axes[3][1] = {0, 0, 0};
  auto r = frame_field_from_axes(axes);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::input);
  EXPECT_NE(r.error().message.find("vertex 3"), std::string::npos) << r.error().message;
  axes[3][1] = {0, 1, 0};
  axes[2][0] = {std::nan(""), 0, 0};
  r = frame_field_from_axes(axes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("vertex 2"), std::string::npos) << r.error().message;
  axes[2][0] = {1, 0, 0};
  axes[4][2] = {1, 1, 0};  // coplanar with X and Y
  r = frame_field_from_axes(axes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("vertex 4"), std::string::npos) << r.error().message;
  EXPECT_TRUE(frame_field_from_axes({}).ok());
}

// ---------------------------------------------------------------------------------------------
// The linear algebra on its own: random constraint bases.

TEST(GenerateConstrainedSystem, ConjugateGradientsSolveTheSystemCholmodFactors) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(4));
  std::mt19937 rng(11);
  std::normal_distribution<double> nd;
  frame_detail::ConstrainedSpace space;
  const std::size_t nv = mesh.num_vertices();
  space.kind.assign(nv, frame_detail::DofKind::free);
  space.normal_index.assign(nv, 0);
  std::vector<SH9> known(nv, SH9::Zero());
  for (std::size_t v = 0; v < nv; ++v) {
    if (!mesh.is_boundary_vertex(VertexId(static_cast<std::uint32_t>(v)))) continue;
    Eigen::Matrix<double, 9, 3> m;
    for (int i = 0; i < 27; ++i) m.data()[i] = nd(rng);
    const Eigen::Matrix<double, 9, 3> qm = m.householderQr().householderQ() * Eigen::Matrix<double, 9, 3>::Identity();
    if (v % 3 == 0) {
      space.kind[v] = frame_detail::DofKind::fixed;
      known[v] = qm.col(2);
    } else {
      space.kind[v] = frame_detail::DofKind::normal;
      space.normal_index[v] = static_cast<std::uint32_t>(space.normal_basis.size());
      space.normal_basis.push_back({qm.col(0), qm.col(1)});
      known[v] = 0.7 * qm.col(2);
    }
  }
  const auto weights = frame_detail::edge_weights(mesh, EdgeWeights::cotan);
  const auto graph = frame_detail::vertex_graph(mesh, weights);
  const auto mass = frame_detail::lumped_mass(mesh);
  for (auto [alpha, beta] : {std::pair{0.0, 1.0}, std::pair{1.0, 0.05}}) {
    frame_detail::ConstrainedSystem cg(graph, mass, space, LinearSolver::conjugate_gradient);
    frame_detail::ConstrainedSystem ch(graph, mass, space, LinearSolver::cholmod);
    ASSERT_TRUE(cg.set_operator(alpha, beta).ok());
    ASSERT_TRUE(ch.set_operator(alpha, beta).ok());
    std::vector<SH9> b;
    cg.apply(known, b);
    for (SH9& x : b) x = -x;
    std::vector<SH9> x_cg(nv, SH9::Zero()), x_ch;
    auto info = cg.solve(b, x_cg, 1e-12, 1000);
    ASSERT_TRUE(info.ok());
    EXPECT_TRUE(info->converged);
    EXPECT_GT(info->iterations, 1);
    ASSERT_TRUE(ch.solve(b, x_ch, 1e-12, 1000).ok());
    std::vector<SH9> ax;
    cg.apply(x_ch, ax);
    double residual = 0, scale = 0, diff = 0, size = 0;
    for (std::size_t v = 0; v < nv; ++v) {
      residual += (ax[v] - b[v]).squaredNorm();
      scale += b[v].squaredNorm();
      diff += (x_cg[v] - x_ch[v]).squaredNorm();
      size += x_ch[v].squaredNorm();
      // Solutions live in the space: zero on fixed vertices, in span(B) on normal ones.
      if (space.kind[v] == frame_detail::DofKind::fixed) ASSERT_EQ(x_cg[v].norm(), 0.0);
      if (space.kind[v] == frame_detail::DofKind::normal) {
        const auto& bb = space.normal_basis[space.normal_index[v]];
        const SH9 in = bb[0] * bb[0].dot(x_cg[v]) + bb[1] * bb[1].dot(x_cg[v]);
        ASSERT_LT((in - x_cg[v]).norm(), 1e-12);
      }
    }
    EXPECT_LT(std::sqrt(residual / scale), 1e-10);
    EXPECT_LT(std::sqrt(diff / size), 1e-9);
  }
  // L - 0.001 M with nothing constrained: positive diagonal, but indefinite (the constant vector).
  // CHOLMOD's failure is an error value, and it prints nothing.
  frame_detail::ConstrainedSpace none;
  none.kind.assign(nv, frame_detail::DofKind::free);
  none.normal_index.assign(nv, 0);
  frame_detail::ConstrainedSystem indefinite(graph, mass, none, LinearSolver::cholmod);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const Status s = indefinite.set_operator(-1e-3, 1.0);
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("not positive definite"), std::string::npos) << s.error().message;
}

TEST(GenerateConstrainedSystem, CotanWeightsReproduceLinearFunctions) {
  const TetMesh mesh = fixtures::make_mesh(fixtures::grid_cube(3, {1, 1, 0}, 0.3));
  const auto w = frame_detail::edge_weights(mesh, EdgeWeights::cotan);
  const auto graph = frame_detail::vertex_graph(mesh, w);
  for (double x : w) EXPECT_GT(x, 0.0);
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v) {
    if (mesh.is_boundary_vertex(VertexId(static_cast<std::uint32_t>(v)))) continue;
    Vec3 s{0, 0, 0};
    for (std::uint32_t k = graph.offsets[v]; k < graph.offsets[v + 1]; ++k) {
      s = s + graph.weights[k] * (mesh.point(VertexId(graph.neighbours[k])) - mesh.point(VertexId(static_cast<std::uint32_t>(v))));
    }
    EXPECT_LT(norm(s), 1e-12) << "vertex " << v;
  }
  const auto m = frame_detail::lumped_mass(mesh);
  double total = 0;
  for (double x : m) total += x;
  EXPECT_NEAR(total, 1.0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// A real CAD part: the rotated unit cube of the HexMe set.

TEST(GenerateFrameField, HexMeCubeFieldIsTheCubeFrame) {
  LoadOptions load;
  load.target_tets = 20000;
  auto model = load_model(DUALBLOCK_SHARED_DIR "/models/hexme/s01o_cube.geo", load);
  ASSERT_TRUE(model.ok()) << model.error().message;
  const TetMesh& mesh = model->mesh;
  // The cube's axes from its boundary normals: the first face normal, the face normal most
  // orthogonal to it, their cross product.
  const auto normal = [&](std::size_t f) {
    const Vec3 n = mesh.boundary_face_normal(BoundaryFaceId(static_cast<std::uint32_t>(f)));
    return Eigen::Vector3d(n[0], n[1], n[2]);
  };
  const Eigen::Vector3d a = normal(0);
  Eigen::Vector3d b = normal(1);
  for (std::size_t f = 1; f < mesh.num_boundary_faces(); ++f) {
    if (std::abs(normal(f).dot(a)) < std::abs(b.dot(a))) b = normal(f);
  }
  Eigen::Matrix3d axes;
  axes << a, b, a.cross(b);
  const Eigen::Quaterniond cube(closest_rotation(axes));

  const auto result = generate_frame_field(mesh, model->geometry);
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_LT(max_angle_to(result->field, cube), 1.0 * kDeg);
  EXPECT_LT(result->metrics.alignment_deg_max, 0.01);
  EXPECT_LT(result->metrics.energy_per_edge, 1e-6);
  const auto constraints = boundary_constraints(mesh, model->geometry);
  std::size_t locked = 0;
  for (const auto& c : constraints) locked += c.kind == BoundaryConstraint::Kind::locked ? 1 : 0;
  EXPECT_GT(locked, 8u);
}

// Timing on a real part (run by hand: --gtest_also_run_disabled_tests; DUALBLOCK_TIMING_TETS, a
// comma-separated list, overrides the sizes).
TEST(GenerateFrameField, DISABLED_TimingS7) {
  std::vector<std::size_t> sizes = {134000, 350000, 900000};
  if (const char* env = std::getenv("DUALBLOCK_TIMING_TETS")) {
    sizes.clear();
    for (std::string s = env; !s.empty();) {
      const std::size_t comma = s.find(',');
      sizes.push_back(std::stoul(s.substr(0, comma)));
      s = comma == std::string::npos ? "" : s.substr(comma + 1);
    }
  }
  for (std::size_t tets : sizes) {
    LoadOptions load;
    load.target_tets = tets;
    auto model = load_model(DUALBLOCK_SHARED_DIR "/models/mambo/Simple/S7.step", load);
    ASSERT_TRUE(model.ok()) << model.error().message;
    FrameFieldOptions options;
    const auto start = std::chrono::steady_clock::now();
    const auto result = generate_frame_field(model->mesh, model->geometry, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(result.ok()) << result.error().message;
    const auto& m = result->metrics;
    std::printf("S7 %zu tets %zu vertices: %.2f s (init %.2f s, %d CG), %d MBO iterations (%d CG), energy %.6g "
                "(%.3g per edge, initial %.6g), alignment max %.3g mean %.3g deg\n",
                model->mesh.num_tets(), model->mesh.num_vertices(), seconds, m.init_seconds, m.init_solver_iterations,
                m.iterations, m.mbo_solver_iterations, m.energy, m.energy_per_edge, result->energy_history.front(),
                m.alignment_deg_max, m.alignment_deg_mean);
  }
}

}  // namespace
}  // namespace dualblock
