#pragma once
// gmsh's .msh reader allocates by the counts a file declares before it reads the data (a 100-byte
// file declaring 3e8 nodes took 7 GB and half a minute to fail), and gmsh 4.8 corrupts its heap on
// files whose layout does not match their version line. check_msh_counts reads the file first and
// refuses what gmsh would misread: a version gmsh does not write; any count larger than the bytes
// after it can hold; blocks that do not add up to their section's count; node tags outside the
// section's range; elements naming nodes that are not there; bounding entities not in $Entities;
// element types other than 1-31; a section whose data does not end at its $End marker. Versions
// 2.x, 4.0 and 4.1, ASCII and binary (binary 4.0 is refused).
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
