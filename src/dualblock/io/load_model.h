#pragma once
// load_model: any supported model file -> Model (tet mesh + geometry + file data).
//
// | extension                          | reader                  | geometry from                          |
// |------------------------------------|-------------------------|----------------------------------------|
// | .step .stp .igs .iges .brep .geo   | gmsh + OpenCASCADE      | CAD entities (exact projection)        |
// | .msh (v2, v4.1)                    | gmsh                    | the file's entities, else features     |
// | .vtk (legacy ASCII)                | read_vtk                | GMDS BND_*_COLOR, else features        |
// | .mesh (MEDIT)                      | read_medit              | triangle references, else features     |
#include <filesystem>

#include "dualblock/core/error.h"
#include "dualblock/core/log.h"
#include "dualblock/io/gmsh_loader.h"
#include "dualblock/io/model.h"

namespace dualblock {

using LoadOptions = GmshLoadOptions;

// Errors are input errors naming the file (and line for text formats).
Expected<Model> load_model(const std::filesystem::path& path, const LoadOptions& options = {},
                           const Callbacks& callbacks = {});

}  // namespace dualblock
