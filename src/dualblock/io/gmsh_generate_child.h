#pragma once
// gmsh's 3D meshing (generate(3) with the options already set) in a forked child process, so that
// it reports progress and can be stopped: gmsh 4.8 has neither a progress hook nor a way to
// interrupt generate, and a mesh of 350k tets takes tens of seconds.
#include <cstddef>
#include <string>
#include <vector>

#include "dualblock/core/error.h"
#include "dualblock/core/log.h"

namespace dualblock {

struct GenerateInChildOptions {
  // The progress step reported ("mesh"), with fractions read from gmsh's own lines.
  std::string step = "mesh";
  // About how many tets the mesh will have: scales the progress of the 3D refinement.
  double expected_tets = 0;
};

struct GenerateInChildResult {
  // What gmsh logged while meshing (its "Error: ..." lines included), in order.
  std::vector<std::string> messages;
};

// Meshes the current gmsh model (which must have no mesh) in a child process and adds the child's
// nodes and elements to it, entity by entity, with the same tags, coordinates and parametric
// coordinates: the model then holds the mesh an in-process generate(3) gives (tests compare them).
// The child prints gmsh's lines to a pipe; each one that moves the work on is reported through
// callbacks.progress(step, fraction), and a progress callback that throws (a cancel) kills the
// child and rethrows, leaving the model without a mesh.
// Errors: no child could be started (fork), gmsh threw or crashed in the child, the child's data
// was cut short. The gmsh session must be held (GmshSession's lock) by the caller.
// Cost: gmsh's meshing plus one copy of the mesh through a pipe, O(#nodes + #elements).
Expected<GenerateInChildResult> generate_mesh_in_child(const GenerateInChildOptions& options = {},
                                                       const Callbacks& callbacks = {});

// The fraction of generate(3) that a gmsh line says is done, or a negative number for a line that
// says nothing about it. `fraction` is the last fraction (lines of a stage move on from it);
// `surface_nodes` is filled from the "Tetrahedrizing N nodes" line and used to scale the
// refinement's "It. K - K nodes created" lines by expected_tets.
double generate_progress_from_line(const std::string& line, double fraction, double expected_tets,
                                   std::size_t& surface_nodes);

}  // namespace dualblock
