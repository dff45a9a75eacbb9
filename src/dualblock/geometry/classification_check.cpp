#include "dualblock/geometry/classification_check.h"

#include <algorithm>
#include <string>

#include "dualblock/geometry/boundary_edges.h"

namespace dualblock {
namespace {

// Counts problems and keeps the first message.
class Problems {
 public:
  void add(const std::string& message) {
    if (count_++ == 0) first_ = message;
  }
  std::size_t count() const { return count_; }
  Status result() const {
    if (count_ == 0) return Ok{};
    return input_error(first_ + " (" + std::to_string(count_) + (count_ == 1 ? " problem" : " problems") +
                       " in the classification)");
  }

 private:
  std::size_t count_ = 0;
  std::string first_;
};

std::string str(std::size_t x) { return std::to_string(x); }

const char* dim_name(std::uint8_t dim) {
  static const char* const kNames[] = {"geometric vertex", "curve", "surface", "volume"};
  return dim < 4 ? kNames[dim] : "entity";
}

template <class IdT>
void check_ids(Problems& problems, const std::vector<IdT>& ids, std::size_t limit, const std::string& owner,
               const char* what) {
  for (IdT id : ids) {
    if (!id.valid() || id.index() >= limit) {
      problems.add(owner + " refers to " + what + " " + (id.valid() ? str(id.index()) : std::string("(invalid)")) +
                   " out of range (" + str(limit) + ")");
    }
  }
}

}  // namespace

Status check_classification(const TetMesh& mesh, const GeometryModel& geometry) {
  const std::size_t nv = mesh.num_vertices();
  const std::size_t nf = mesh.num_boundary_faces();
  if (geometry.vertex_classification.size() != nv) {
    return input_error("vertex classification has " + str(geometry.vertex_classification.size()) +
                       " entries for " + str(nv) + " mesh vertices");
  }
  if (geometry.face_surface.size() != nf) {
    return input_error("face surfaces has " + str(geometry.face_surface.size()) + " entries for " + str(nf) +
                       " boundary faces");
  }
  const std::size_t counts[4] = {geometry.vertices.size(), geometry.curves.size(), geometry.surfaces.size(),
                                 geometry.volumes.size()};
  Problems problems;

  for (std::size_t g = 0; g < geometry.vertices.size(); ++g) {
    check_ids(problems, geometry.vertices[g].curves, counts[1], "geometric vertex " + str(g), "curve");
  }
  for (std::size_t c = 0; c < geometry.curves.size(); ++c) {
    const GeomCurve& curve = geometry.curves[c];
    check_ids(problems, curve.vertices, counts[0], "curve " + str(c), "geometric vertex");
    check_ids(problems, curve.surfaces, counts[2], "curve " + str(c), "surface");
    if (curve.vertices.size() > 2) problems.add("curve " + str(c) + " has " + str(curve.vertices.size()) + " end vertices");
  }
  for (std::size_t s = 0; s < geometry.surfaces.size(); ++s) {
    const GeomSurface& surface = geometry.surfaces[s];
    check_ids(problems, surface.curves, counts[1], "surface " + str(s), "curve");
    check_ids(problems, surface.volumes, counts[3], "surface " + str(s), "volume");
    check_ids(problems, surface.faces, nf, "surface " + str(s), "boundary face");
  }
  for (std::size_t v = 0; v < geometry.volumes.size(); ++v) {
    check_ids(problems, geometry.volumes[v].surfaces, counts[2], "volume " + str(v), "surface");
  }

  for (std::size_t v = 0; v < nv; ++v) {
    const Classification cls = geometry.vertex_classification[v];
    const bool boundary = mesh.is_boundary_vertex(VertexId(static_cast<std::uint32_t>(v)));
    if (cls.dim > 3) {
      problems.add("vertex " + str(v) + " is classified on dimension " + str(cls.dim));
    } else if (boundary && cls.dim == 3) {
      problems.add("vertex " + str(v) + " is on the boundary but classified on volume " + str(cls.id));
    } else if (!boundary && cls.dim != 3) {
      problems.add("vertex " + str(v) + " is interior but classified on " + dim_name(cls.dim) + " " + str(cls.id));
    } else if (cls.id >= counts[cls.dim]) {
      problems.add("vertex " + str(v) + " is classified on " + dim_name(cls.dim) + " " + str(cls.id) +
                   " out of range (" + str(counts[cls.dim]) + ")");
    }
  }

  // How many surfaces list each face, and whether the face's own surface is one of them.
  std::vector<std::uint32_t> listed(nf, 0);
  std::vector<std::uint8_t> listed_by_own(nf, 0);
  for (std::size_t s = 0; s < geometry.surfaces.size(); ++s) {
    for (BoundaryFaceId f : geometry.surfaces[s].faces) {
      if (!f.valid() || f.index() >= nf) continue;
      ++listed[f.index()];
      if (geometry.face_surface[f.index()] == SurfaceId(static_cast<std::uint32_t>(s))) listed_by_own[f.index()] = 1;
    }
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const SurfaceId s = geometry.face_surface[f];
    if (!s.valid() || s.index() >= counts[2]) {
      problems.add("boundary face " + str(f) + " is on surface " + (s.valid() ? str(s.index()) : std::string("(invalid)")) +
                   " out of range (" + str(counts[2]) + ")");
    } else if (!listed_by_own[f]) {
      problems.add("boundary face " + str(f) + " is on surface " + str(s.index()) + " but not in its face list");
    } else if (listed[f] != 1) {
      problems.add("boundary face " + str(f) + " is listed by " + str(listed[f]) + " surfaces");
    }
  }

  const BoundaryEdges edges = build_boundary_edges(mesh);
  for (std::size_t c = 0; c < geometry.curves.size(); ++c) {
    const GeomCurve& curve = geometry.curves[c];
    for (const auto& segment : curve.segments) {
      const std::string name = "segment (" + str(segment[0].value) + ", " + str(segment[1].value) + ") of curve " + str(c);
      if (segment[0].index() >= nv || segment[1].index() >= nv) {
        problems.add(name + " has a vertex out of range (" + str(nv) + ")");
        continue;
      }
      if (!edges.find(segment[0], segment[1])) {
        problems.add(name + " is not an edge of the boundary");
        continue;
      }
      for (VertexId v : segment) {
        const Classification cls = geometry.vertex_classification[v.index()];
        const bool on_curve = cls.dim == 1 && cls.id == c;
        const bool on_end = cls.dim == 0 && std::find(curve.vertices.begin(), curve.vertices.end(),
                                                      GeomVertexId(cls.id)) != curve.vertices.end();
        if (!on_curve && !on_end) {
          problems.add(name + ": vertex " + str(v.index()) + " is classified on " + dim_name(cls.dim) + " " +
                       str(cls.id) + ", not on the curve or its end vertices");
        }
      }
    }
  }
  return problems.result();
}

}  // namespace dualblock
