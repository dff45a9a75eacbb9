#pragma once
// A model file must not run code: gmsh's .geo parser executes shell commands (System, SystemCall),
// reads and writes files (Include, Merge, Save, Printf > "file"), reads the environment and can end
// the process (Exit). check_geo_script reads a .geo (and what it includes) before gmsh does and
// refuses all of that, except Include/Merge/ShapeFromFile of a literal path inside the model's own
// folder. A user who trusts the file passes trust_geo (`--trust-geo`, load field "trust_geo").
//
// run_with_time_limit parses a .geo once in a child process first, so that a script that never
// ends (an endless loop) is stopped after a time limit instead of hanging the session.
#include <filesystem>

#include "dualblock/core/error.h"
#include "dualblock/core/log.h"

namespace dualblock {

// Errors (input): "FILE:LINE: 'SystemCall' runs a shell command; refused (a model file may not run
// commands; pass --trust-geo if you trust it)". Cost: O(size of the file and what it includes).
Status check_geo_script(const std::filesystem::path& file);

// A .msh that does not start with '$' is parsed by gmsh as a .geo script: refused; so is one that
// declares more than it holds (check_msh_file_counts, io/msh_precheck.h).
Status check_msh_header(const std::filesystem::path& file);

// Parses `file` with gmsh::merge in a forked child (gmsh must be initialised and locked by the
// caller) and waits at most `seconds`; a child still running then is killed and the error says so,
// and so does a child that crashed (gmsh 4.8 aborts on some corrupt .msh files). A child that fails
// otherwise is no error here: the caller's own merge reports gmsh's message. Used for .geo scripts
// (endless loops) and .msh files; costs one extra parse.
// While it waits it reports progress ("read", fraction unknown) every 0.1 s after the first 0.1 s: a
// progress callback that throws (the server's cancel) kills the child, and the error says the
// parse was stopped and why ("cancelled").
Status dry_run_geo(const std::filesystem::path& file, double seconds, const Callbacks& callbacks = {});

}  // namespace dualblock
