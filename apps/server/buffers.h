#pragma once
// Compact binary buffers for the browser: a small JSON header naming typed arrays, then the arrays.
//
// Layout (little endian):  "DBB1" | u32 header bytes H (a multiple of 4) | H bytes of JSON (space
// padded) | arrays, each at header.arrays[i].offset from the start of the data (4-byte aligned).
// header = {"arrays": [{"name", "type": "f32"|"u32"|"i32", "count", "offset"}], "meta": {...}}.
// Every element is 4 bytes, so a typed-array view on the data needs no copy in the browser.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dualblock/blocks/block_structure.h"
#include "dualblock/dual/dual_structure.h"
#include "dualblock/frame/frame_field.h"
#include "dualblock/hex/hex_mesh.h"
#include "dualblock/io/model.h"
#include "dualblock/sheets/dual_sheet.h"
#include "dualblock/singularity/singularity_graph.h"

namespace dualblock::server {

class BufferWriter {
 public:
  void add(const std::string& name, const std::vector<float>& values);
  void add(const std::string& name, const std::vector<std::uint32_t>& values);
  void add(const std::string& name, const std::vector<std::int32_t>& values);
  nlohmann::json& meta() { return meta_; }
  std::string finish() const;

 private:
  void add_raw(const std::string& name, const char* type, const void* data, std::size_t count);
  nlohmann::json arrays_ = nlohmann::json::array();
  nlohmann::json meta_ = nlohmann::json::object();
  std::string data_;
};

// Parses a buffer back (tests, benchmarks): the header and the raw bytes of each array.
struct ParsedBuffer {
  nlohmann::json header;
  std::string data;
  bool ok = false;
  std::vector<float> f32(const std::string& name) const;
  std::vector<std::uint32_t> u32(const std::string& name) const;
  std::size_t count(const std::string& name) const;  // 0 when absent
};
ParsedBuffer parse_buffer(const std::string& bytes);

// The boundary surface: positions (boundary vertices only, f32 x3), triangles (u32 x3, outward),
// surface (u32 per triangle, UINT32_MAX when unclassified), curve segments (u32 x2, sharp curves),
// meta {vertices, triangles, surfaces, bbox}. Cost: O(#boundary faces).
std::string boundary_buffer(const Model& model);

// Singular lines as polylines (positions f32 x3, line_offsets u32 #lines+1, valence i32, mixed u32),
// singular points (point_positions f32 x3, point_boundary u32).
std::string singularity_buffer(const TetMesh& mesh, const SingularityGraph& graph);

// The frames of the (at most max_count) mesh vertices nearest `at` within `radius`:
// positions f32 x3, axes f32 x9 (three unit axes per vertex). Cost: O(#V).
std::string frames_buffer(const TetMesh& mesh, const FrameField& field, const Vec3& at, double radius,
                          std::size_t max_count);

// A sheet's display surface: positions f32 x3, triangles u32 x3; meta: the sheet's summary.
std::string sheet_buffer(const DualSheet& sheet, std::uint32_t id, const nlohmann::json& summary);

// Zone per boundary triangle (u32, UINT32_MAX: no zone nearby), in boundary_buffer's order; a
// triangle whose tet lies in a sheet takes the zone of a tet around its vertices.
std::string zones_buffer(const TetMesh& mesh, const DualStructure& dual, const nlohmann::json& validity);

// The plane section of the tets: positions f32 x3, triangles u32 x3, tet u32 per triangle, zone u32 per
// triangle (when dual is given). Cost: O(#T).
std::string section_buffer(const TetMesh& mesh, const Vec3& origin, const Vec3& normal, const DualStructure* dual);

// Blocks: corners f32 (8 x3 per block, VTK order), jacobian f32 per block.
std::string blocks_buffer(const BlockStructure& blocks, const nlohmann::json& summary);

// Hex mesh for display: positions (boundary nodes) f32 x3, quads u32 x4 (outward), quad_hex u32,
// scaled Jacobian f32 per hex (min over corners), hex centroids f32 x3; meta: histogram.
std::string hex_buffer(const HexMesh& hex, const std::vector<double>& scaled_jacobian, const nlohmann::json& summary);

// The hexes a plane cuts (corners on both sides), whole, for a section that shows the cells inside:
// positions f32 x3, quads u32 x4 (6 per hex, outward), quad_hex u32; meta: {hexes}. Cost: O(#hexes).
std::string hex_section_buffer(const HexMesh& hex, const Vec3& origin, const Vec3& normal);

// 20 bins over [-1, 1]: {bins: [{lo, hi, count}], min, mean, inverted}.
nlohmann::json jacobian_histogram(const std::vector<double>& scaled_jacobian, int bins = 20);

}  // namespace dualblock::server
