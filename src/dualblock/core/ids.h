#pragma once
// Strong typed indices into flat arrays (cf. OpenVolumeMesh handles).
#include <cstdint>
#include <functional>
#include <limits>

namespace dualblock {

template <class Tag>
struct Id {
  using value_type = std::uint32_t;
  static constexpr value_type invalid_value = std::numeric_limits<value_type>::max();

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

}  // namespace dualblock

template <class Tag>
struct std::hash<dualblock::Id<Tag>> {
  std::size_t operator()(dualblock::Id<Tag> id) const noexcept { return std::hash<std::uint32_t>()(id.value); }
};
