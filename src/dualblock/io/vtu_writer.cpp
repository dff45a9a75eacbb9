#include "dualblock/io/vtu_writer.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "dualblock/io/atomic_write.h"
#include "dualblock/io/export_hex_mesh.h"

namespace dualblock {

// The appended block is the host's memory copied as is; VTK's byte_order must match it.
static_assert(std::endian::native == std::endian::little, "the VTU writer assumes a little-endian host");

namespace {

// Appended arrays: each is a UInt64 byte count then the bytes; `offset` is where the count
// starts, counted from the byte after the '_' marker.
class AppendedData {
 public:
  explicit AppendedData(std::size_t reserve) { bytes_.reserve(reserve); }

  template <class T>
  std::uint64_t add(std::size_t count, auto&& value_at) {
    const std::uint64_t offset = bytes_.size();
    const std::uint64_t size = count * sizeof(T);
    const std::size_t start = bytes_.size();
    bytes_.resize(start + sizeof(size) + size);
    char* out = bytes_.data() + start;
    std::memcpy(out, &size, sizeof(size));
    out += sizeof(size);
    for (std::size_t i = 0; i < count; ++i) {
      const T v = value_at(i);
      std::memcpy(out + i * sizeof(T), &v, sizeof(T));
    }
    return offset;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

}  // namespace

Status write_hex_vtu(const std::filesystem::path& path, const HexMesh& mesh,
                     const std::vector<double>* scaled_jacobian) {
  if (Status s = check_hex_mesh(path, mesh); !s) return s;
  const std::size_t np = mesh.points.size();
  const std::size_t nh = mesh.hexes.size();
  if (scaled_jacobian && scaled_jacobian->size() != nh)
    return internal_error(fmt::format("{}: {} scaled Jacobian values for {} hexes", path.string(),
                                      scaled_jacobian->size(), nh));
  if (np > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    return input_error(fmt::format("{}: {} points is more than VTU's Int32 connectivity holds", path.string(), np));
  const bool with_dim = !mesh.point_on.empty();

  AppendedData data(np * 25 + nh * 54 + 128);
  std::uint64_t dim_offset = 0, sj_offset = 0;
  if (with_dim) dim_offset = data.add<std::uint8_t>(np, [&](std::size_t i) { return mesh.point_on[i].dim; });
  const std::uint64_t block_offset =
      data.add<std::int32_t>(nh, [&](std::size_t h) { return static_cast<std::int32_t>(mesh.hex_block[h]); });
  if (scaled_jacobian)
    sj_offset = data.add<double>(nh, [&](std::size_t h) { return (*scaled_jacobian)[h]; });
  const std::uint64_t points_offset =
      data.add<double>(3 * np, [&](std::size_t i) { return mesh.points[i / 3][i % 3]; });
  const std::uint64_t conn_offset =
      data.add<std::int32_t>(8 * nh, [&](std::size_t i) { return static_cast<std::int32_t>(mesh.hexes[i / 8][i % 8]); });
  const std::uint64_t offsets_offset =
      data.add<std::int64_t>(nh, [&](std::size_t h) { return static_cast<std::int64_t>(8 * (h + 1)); });
  const std::uint64_t types_offset = data.add<std::uint8_t>(nh, [](std::size_t) { return std::uint8_t{12}; });

  std::string out;
  out.reserve(data.bytes().size() + 2048);
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  out += "  <UnstructuredGrid>\n";
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", np, nh);
  if (with_dim) {
    out += "      <PointData Scalars=\"dim\">\n";
    out += fmt::format("        <DataArray type=\"UInt8\" Name=\"dim\" format=\"appended\" offset=\"{}\"/>\n",
                       dim_offset);
    out += "      </PointData>\n";
  }
  out += scaled_jacobian ? "      <CellData Scalars=\"scaled_jacobian\">\n" : "      <CellData Scalars=\"block\">\n";
  out += fmt::format("        <DataArray type=\"Int32\" Name=\"block\" format=\"appended\" offset=\"{}\"/>\n",
                     block_offset);
  if (scaled_jacobian)
    out += fmt::format(
        "        <DataArray type=\"Float64\" Name=\"scaled_jacobian\" format=\"appended\" offset=\"{}\"/>\n",
        sj_offset);
  out += "      </CellData>\n";
  out += "      <Points>\n";
  out += fmt::format(
      "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"appended\" "
      "offset=\"{}\"/>\n",
      points_offset);
  out += "      </Points>\n";
  out += "      <Cells>\n";
  out += fmt::format(
      "        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"appended\" offset=\"{}\"/>\n", conn_offset);
  out += fmt::format("        <DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"{}\"/>\n",
                     offsets_offset);
  out += fmt::format("        <DataArray type=\"UInt8\" Name=\"types\" format=\"appended\" offset=\"{}\"/>\n",
                     types_offset);
  out += "      </Cells>\n";
  out += "    </Piece>\n";
  out += "  </UnstructuredGrid>\n";
  out += "  <AppendedData encoding=\"raw\">\n   _";
  out += data.bytes();
  out += "\n  </AppendedData>\n</VTKFile>\n";
  return write_file_atomically(path, out);
}

}  // namespace dualblock
