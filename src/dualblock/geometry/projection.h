#pragma once
// BoundaryProjector: closest points on the surfaces and curves of a GeometryModel.
#include <limits>
#include <vector>

#include "dualblock/core/ids.h"
#include "dualblock/core/vec3.h"
#include "dualblock/geometry/aabb_tree.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct ProjectionResult {
  Vec3 point{};
  double distance = std::numeric_limits<double>::infinity();  // |point - query|
};

struct BoundaryProjectionResult {
  Vec3 point{};
  double distance = std::numeric_limits<double>::infinity();
  SurfaceId surface;     // surface of `face`
  BoundaryFaceId face;   // the closest boundary face (discrete search)
};

// Projects points onto the model. With geometry.cad set, surface and curve projections are the
// CAD's (on the untrimmed surface or curve: what the hex mesher's smoothing and transfinite faces
// follow across tangent joins); otherwise they are the exact closest points on the surface's boundary
// triangles / the curve's segments, found through one AABB tree per entity. The trimmed variants
// stay on the model's face / arc.
//
// Lifetime: keeps references to `mesh` and `geometry`; both must outlive the projector and not
// change while it is used. Queries are const and safe to run from several threads.
// Construction cost: O(#BF log #BF + #segments log #segments); each query about O(log n).
class BoundaryProjector {
 public:
  BoundaryProjector(const TetMesh& mesh, const GeometryModel& geometry);

  // surface < geometry.surfaces.size() (asserted). A surface without faces (discrete) gives
  // {p, infinity}.
  ProjectionResult project_on_surface(SurfaceId surface, const Vec3& p) const;
  // curve < geometry.curves.size() (asserted). A curve without segments (discrete) gives {p, infinity}.
  ProjectionResult project_on_curve(CurveId curve, const Vec3& p) const;
  // On the trimmed face / arc: the CAD's projection of p when it lies on the entity's triangles /
  // segments (within a quarter of their edge length), else the CAD projection of the closest triangle
  // / segment point (the CAD surface extends beyond its face: the cylinder of an arc). Without CAD,
  // the same as above.
  ProjectionResult project_on_trimmed_surface(SurfaceId surface, const Vec3& p) const;
  ProjectionResult project_on_trimmed_curve(CurveId curve, const Vec3& p) const;
  // The closest point over all boundary faces and the surface it lies on. With CAD the point is
  // then the CAD projection onto that surface. A mesh without boundary faces gives {p, infinity}.
  BoundaryProjectionResult project_on_boundary(const Vec3& p) const;
  // The same on the mesh's boundary triangles only (never the CAD): the part as the tets see it.
  BoundaryProjectionResult project_on_boundary_facets(const Vec3& p) const;

  const TetMesh& mesh() const { return mesh_; }
  const GeometryModel& geometry() const { return geometry_; }

 private:
  const TetMesh& mesh_;
  const GeometryModel& geometry_;
  std::vector<AabbTree> surface_trees_;  // primitive i: geometry.surfaces[s].faces[i]
  std::vector<AabbTree> curve_trees_;    // primitive i: geometry.curves[c].segments[i]
  AabbTree boundary_tree_;               // primitive i: boundary face i
};

// Exact closest point on triangle (a, b, c) to p (degenerate triangles allowed).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);
// Exact closest point on segment [a, b] to p.
Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b);

}  // namespace dualblock
