#pragma once
// Strong typed indices into flat arrays (cf. OpenVolumeMesh handles).
#include <cstdint>
#include <functional>
#include <limits>

namespace dualblock {

// The one "no such index" value: every Id's invalid value, and the sentinel of the raw uint32
// index arrays that leave the library (buffers, files) or that stages below share.
inline constexpr std::uint32_t kInvalidIndex = std::numeric_limits<std::uint32_t>::max();

template <class Tag>
struct Id {
  using value_type = std::uint32_t;
  static constexpr value_type invalid_value = kInvalidIndex;

  value_type value = invalid_value;

  constexpr Id() = default;
  constexpr explicit Id(value_type v) : value(v) {}
  constexpr bool valid() const { return value != invalid_value; }
  constexpr std::size_t index() const { return value; }
  static constexpr Id invalid() { return Id(); }

  friend constexpr bool operator==(Id a, Id b) { return a.value == b.value; }
  friend constexpr bool operator!=(Id a, Id b) { return a.value != b.value; }
  friend constexpr bool operator<(Id a, Id b) { return a.value < b.value; }
};

struct VertexTag {};
struct TetTag {};
struct EdgeTag {};
struct FaceTag {};  // a boundary face (triangle) of the tet mesh

using VertexId = Id<VertexTag>;
using TetId = Id<TetTag>;
using EdgeId = Id<EdgeTag>;
using BoundaryFaceId = Id<FaceTag>;

// Ids of the dual and primal structures (dual/, blocks/).
struct ZoneTag {};
struct SheetTag {};
struct DualNodeTag {};
struct BlockTag {};
struct BlockFaceTag {};

using ZoneId = Id<ZoneTag>;          // a dual zone (DualStructure::zones)
using SheetId = Id<SheetTag>;        // a sheet (SheetRef::id, the session's numbering)
using DualNodeId = Id<DualNodeTag>;  // a dual node (DualStructure::nodes)
using BlockId = Id<BlockTag>;        // a block (BlockStructure::blocks, BlockTopology::blocks)
using BlockFaceId = Id<BlockFaceTag>;  // a block face (BlockStructure::faces)

}  // namespace dualblock

template <class Tag>
struct std::hash<dualblock::Id<Tag>> {
  std::size_t operator()(dualblock::Id<Tag> id) const noexcept { return std::hash<std::uint32_t>()(id.value); }
};
