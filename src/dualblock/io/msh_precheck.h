#pragma once
// gmsh's .msh reader allocates by the counts a file declares before it reads the data: a 100-byte
// file declaring 3e8 nodes takes 7 GB and half a minute to fail. check_msh_counts reads the file
// first and refuses any count ($Entities, $Nodes, $Elements and their blocks, physical tags,
// $PhysicalNames, $NodeData/$ElementData) larger than the bytes left after it can hold.
// ASCII and binary, versions 2.x and 4.1 (4.0: the section counts only).
#include <filesystem>
#include <string>
#include <string_view>

#include "dualblock/core/error.h"

namespace dualblock {

// Errors (input): "NAME: $Nodes declares 300000000 nodes but only 12 bytes follow; refused (the file
// is truncated or corrupt)". Cost: one pass over the bytes, O(size), no allocation by a count.
Status check_msh_counts(std::string_view bytes, const std::string& name);

// The same on a file (which must be a regular file).
Status check_msh_file_counts(const std::filesystem::path& file);

}  // namespace dualblock
