#pragma once
// GeometryModel: the B-rep topology of a part (vertices, curves, surfaces, volumes, adjacency)
// and the classification of a TetMesh on it. Ids are dense indices into the entity arrays;
// `source_tag` keeps the id the source used (gmsh tag, file colour, MEDIT reference).
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dualblock/core/ids.h"
#include "dualblock/core/vec3.h"

namespace dualblock {

struct GeomVertexTag {};
struct CurveTag {};
struct SurfaceTag {};
struct VolumeTag {};
using GeomVertexId = Id<GeomVertexTag>;
using CurveId = Id<CurveTag>;
using SurfaceId = Id<SurfaceTag>;
using VolumeId = Id<VolumeTag>;

// sharp: a feature (the surfaces meet at an angle); smooth: joins tangent surfaces (fillet boundary);
// seam: bounds a single surface (periodic CAD face). Only sharp curves are features downstream.
enum class CurveKind : std::uint8_t { sharp, smooth, seam };
const char* to_string(CurveKind kind);

struct GeomVertex {
  Vec3 position{};
  std::vector<CurveId> curves;
  // True when the vertex is a feature corner: it ends a sharp curve that does not continue
  // tangentially through it (a seam's end on a circle is not a corner).
  bool corner = false;
  int source_tag = -1;
};

struct GeomCurve {
  CurveKind kind = CurveKind::sharp;
  std::vector<GeomVertexId> vertices;  // 0 (closed loop without vertex), 1 (closed) or 2 end vertices
  std::vector<SurfaceId> surfaces;
  // Mesh edges on the curve, as vertex pairs, in no particular order.
  std::vector<std::array<VertexId, 2>> segments;
  // Largest angle (degrees) between the normals of the two surfaces along the curve; 0 for seams.
  double max_dihedral_deg = 0;
  // Mean of that angle over the curve's segments (what decides smooth or sharp); 0 for seams.
  double mean_dihedral_deg = 0;
  // Whether the two angles above come from the CAD surfaces' normals at samples of the curve
  // (exact, independent of the mesh) or from the mesh's boundary faces along it.
  bool dihedral_from_cad = false;
  int source_tag = -1;
};

struct GeomSurface {
  std::vector<CurveId> curves;
  std::vector<VolumeId> volumes;
  std::vector<BoundaryFaceId> faces;  // boundary faces of the mesh on this surface (outward)
  int source_tag = -1;
};

struct GeomVolume {
  std::vector<SurfaceId> surfaces;
  int source_tag = -1;
};

// Where a mesh vertex lies: on the lowest-dimension entity it belongs to.
struct Classification {
  std::uint8_t dim = 3;     // 0 vertex, 1 curve, 2 surface, 3 volume
  std::uint32_t id = 0;     // index of the entity of that dimension
  friend bool operator==(const Classification&, const Classification&) = default;
};

// Exact projection onto CAD entities (implemented over gmsh in io); absent for discrete models.
class CadProjector {
 public:
  virtual ~CadProjector() = default;
  virtual Vec3 project_on_curve(CurveId curve, const Vec3& p) const = 0;
  virtual Vec3 project_on_surface(SurfaceId surface, const Vec3& p) const = 0;
  // Points of the curve at parameters lo + (i + 0.5)(hi - lo)/n, i < n; empty when the CAD cannot
  // evaluate it.
  virtual std::vector<Vec3> curve_points(CurveId curve, int n) const { (void)curve, (void)n; return {}; }
  // The CAD surface's unit normal at those points of the curve (in the surface parametrisation's
  // orientation, not necessarily outward); a zero vector where it is undefined (a cone's apex).
  virtual std::vector<Vec3> surface_normals_along(CurveId curve, SurfaceId surface, int n) const {
    (void)curve, (void)surface, (void)n;
    return {};
  }
  // The unit normal at the point of the surface closest to p (orientation as above), or zero.
  virtual Vec3 surface_normal(SurfaceId surface, const Vec3& p) const { (void)surface, (void)p; return {0, 0, 0}; }
};

struct GeometryModel {
  std::vector<GeomVertex> vertices;
  std::vector<GeomCurve> curves;
  std::vector<GeomSurface> surfaces;
  std::vector<GeomVolume> volumes;

  std::vector<Classification> vertex_classification;  // #V of the mesh
  std::vector<SurfaceId> face_surface;                // #boundary faces of the mesh

  // Where the topology came from: "cad", "msh", "colors" (GMDS), "references" (MEDIT), "features".
  std::string source;
  std::shared_ptr<const CadProjector> cad;  // null unless loaded from CAD

  std::size_t count_curves(CurveKind kind) const;
};

}  // namespace dualblock
