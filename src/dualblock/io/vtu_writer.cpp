#include "dualblock/io/vtu_writer.h"

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "dualblock/io/atomic_write.h"
#include "dualblock/io/export_hex_mesh.h"

namespace dualblock {

// The appended block is the host's memory copied as is; VTK's byte_order must match it.
static_assert(std::endian::native == std::endian::little, "the VTU writer assumes a little-endian host");

namespace {

// One appended array: a UInt64 byte count then `bytes` bytes that `fill` writes. Arrays that
// HexMesh already holds in VTK's layout are copied in one go; the file is one buffer, so each of
// its pages is touched once (page faults, not formatting, dominate at 1M hexes).
struct Appended {
  std::uint64_t bytes = 0;
  std::function<void(char*)> fill;
  std::uint64_t offset = 0;  // from the byte after the '_' marker
};

template <class T>
Appended copy_of(const T* data, std::size_t count) {
  return {count * sizeof(T), [data, count](char* out) {
            if (count) std::memcpy(out, data, count * sizeof(T));
          }};
}

template <class T, class ValueAt>
Appended computed(std::size_t count, ValueAt value_at) {
  return {count * sizeof(T), [count, value_at](char* out) {
            for (std::size_t i = 0; i < count; ++i) {
              const T v = value_at(i);
              std::memcpy(out + i * sizeof(T), &v, sizeof(T));
            }
          }};
}

std::string data_array(const char* type, const char* name, int components, std::uint64_t offset) {
  const std::string comps = components > 1 ? fmt::format(" NumberOfComponents=\"{}\"", components) : "";
  return fmt::format("        <DataArray type=\"{}\" Name=\"{}\"{} format=\"appended\" offset=\"{}\"/>\n", type, name,
                     comps, offset);
}

}  // namespace

Status write_hex_vtu(const std::filesystem::path& path, const HexMesh& mesh,
                     const std::vector<double>* scaled_jacobian) {
  if (Status s = check_hex_mesh(path, mesh); !s) return s;
  const std::size_t np = mesh.points.size();
  const std::size_t nh = mesh.hexes.size();
  if (scaled_jacobian && scaled_jacobian->size() != nh)
    return internal_error(fmt::format("{}: {} scaled Jacobian values for {} hexes", path.string(),
                                      scaled_jacobian->size(), nh));
  // Node and block indices below 2^31 have the same bits as UInt32 and Int32.
  if (np > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    return input_error(fmt::format("{}: {} points is more than VTU's Int32 connectivity holds", path.string(), np));
  static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(mesh.hexes[0]) == 8 * sizeof(std::uint32_t));
  const bool with_dim = !mesh.point_on.empty();

  enum { kDim, kBlock, kQuality, kPoints, kConnectivity, kOffsets, kTypes, kCount };
  std::array<Appended, kCount> arrays;
  if (with_dim) arrays[kDim] = computed<std::uint8_t>(np, [&](std::size_t i) { return mesh.point_on[i].dim; });
  arrays[kBlock] = copy_of(mesh.hex_block.data(), nh);
  if (scaled_jacobian) arrays[kQuality] = copy_of(scaled_jacobian->data(), nh);
  arrays[kPoints] = copy_of(reinterpret_cast<const double*>(mesh.points.data()), 3 * np);
  arrays[kConnectivity] = copy_of(reinterpret_cast<const std::uint32_t*>(mesh.hexes.data()), 8 * nh);
  arrays[kOffsets] = computed<std::int64_t>(nh, [](std::size_t h) { return static_cast<std::int64_t>(8 * (h + 1)); });
  arrays[kTypes] = computed<std::uint8_t>(nh, [](std::size_t) { return std::uint8_t{12}; });  // VTK_HEXAHEDRON
  std::uint64_t total = 0;
  for (Appended& a : arrays) {
    if (!a.fill) continue;
    a.offset = total;
    total += sizeof(std::uint64_t) + a.bytes;
  }

  std::string header;
  header += "<?xml version=\"1.0\"?>\n";
  header += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  header += "  <UnstructuredGrid>\n";
  header += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", np, nh);
  if (with_dim) {
    header += "      <PointData Scalars=\"dim\">\n";
    header += data_array("UInt8", "dim", 1, arrays[kDim].offset);
    header += "      </PointData>\n";
  }
  header += scaled_jacobian ? "      <CellData Scalars=\"scaled_jacobian\">\n" : "      <CellData Scalars=\"block\">\n";
  header += data_array("Int32", "block", 1, arrays[kBlock].offset);
  if (scaled_jacobian) header += data_array("Float64", "scaled_jacobian", 1, arrays[kQuality].offset);
  header += "      </CellData>\n      <Points>\n";
  header += data_array("Float64", "Points", 3, arrays[kPoints].offset);
  header += "      </Points>\n      <Cells>\n";
  header += data_array("Int32", "connectivity", 1, arrays[kConnectivity].offset);
  header += data_array("Int64", "offsets", 1, arrays[kOffsets].offset);
  header += data_array("UInt8", "types", 1, arrays[kTypes].offset);
  header += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n";
  header += "  <AppendedData encoding=\"raw\">\n   _";
  const std::string_view trailer = "\n  </AppendedData>\n</VTKFile>\n";

  std::string out;
  out.resize(header.size() + total + trailer.size());
  std::memcpy(out.data(), header.data(), header.size());
  char* const appended = out.data() + header.size();
  for (const Appended& a : arrays) {
    if (!a.fill) continue;
    std::memcpy(appended + a.offset, &a.bytes, sizeof(a.bytes));
    a.fill(appended + a.offset + sizeof(a.bytes));
  }
  std::memcpy(appended + total, trailer.data(), trailer.size());
  return write_file_atomically(path, out);
}

}  // namespace dualblock
