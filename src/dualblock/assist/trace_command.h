#pragma once
// Tracing the sheet of a journal command (`sheet`, `boundary_sheet`, `plane_sheet`) on a frame field:
// the one place the command's fields become a trace, shared by the session and the suggestions (a
// suggestion tried here is the sheet the session accepts when the command runs).
#include <nlohmann/json.hpp>

#include "dualblock/core/error.h"
#include "dualblock/frame/frame_field.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/mesh/tet_mesh.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/singularity/singularity_graph.h"

namespace dualblock {

// What a trace reads; every reference must outlive the calls made with it.
struct SheetTracer {
  const TetMesh& mesh;
  const GeometryModel& geometry;
  const FrameField& field;
  const SingularityGraph& singularities;
  const TetLocator& locator;
  const BoundaryProjector& projector;
  const SheetOptions& options;
};

// The command must have passed validate_command. Errors (input): the point outside the part (farther
// than its bounding box grown by its diagonal, or outside the tets for field and plane sheets), a
// zero direction, and the trace's own errors, each prefixed "'cmd' at (x, y, z): ".
// Cost: one trace (O(crossed tets)).
Expected<DualSheet> trace_sheet_command(const nlohmann::json& command, const SheetTracer& in);

// Within the part's bounding box grown by its diagonal: farther points are no pick of the part.
bool near_the_part(const TetMesh& mesh, const Vec3& p);

}  // namespace dualblock
