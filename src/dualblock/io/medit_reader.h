#pragma once
// Reader for MEDIT .mesh ASCII files (gmsh, MMG, ...).
#include <filesystem>
#include <string>
#include <string_view>

#include "dualblock/core/error.h"
#include "dualblock/io/raw_mesh.h"

namespace dualblock {

// Reads "MeshVersionFormatted k", "Dimension 3", Vertices (x y z ref), Tetrahedra (a b c d ref),
// Triangles (a b c ref -> triangles + triangle_refs), up to End (or the end of the file). 1-based
// indices become 0-based. Other known sections (Edges, Corners, Ridges, Required*, Normals, ...) are
// skipped; '#' starts a comment.
// Errors (input_error, "FILE:LINE: what"): missing/unreadable file, unknown keyword, truncation,
// non-numeric values, vertex index out of range, Dimension other than 3. NaN is passed through.
// Never throws. Cost: one pass over the file held in memory.
Expected<RawTetMesh> read_medit(const std::filesystem::path& path);
// The same on a text in memory, named `name` in messages.
Expected<RawTetMesh> parse_medit_text(std::string_view text, const std::string& name);

}  // namespace dualblock
