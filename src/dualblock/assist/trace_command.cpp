#include "dualblock/assist/trace_command.h"

#include "dualblock/sheets/scan_sheet.h"

#include <cmath>

#include <fmt/format.h>

namespace dualblock {

namespace {
Vec3 vec3_of(const nlohmann::json& v) { return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}; }
std::string point_text(const Vec3& p) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", p[0], p[1], p[2]); }
}  // namespace

bool near_the_part(const TetMesh& mesh, const Vec3& p) {
  const auto b = mesh.bounding_box();
  const double diagonal = std::hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]);
  for (int k = 0; k < 3; ++k)
    if (!(p[k] >= b[k] - diagonal && p[k] <= b[k + 3] + diagonal)) return false;
  return true;
}

Expected<DualSheet> trace_sheet_command(const nlohmann::json& command, const SheetTracer& in) {
  const std::string cmd = command.at("cmd").get<std::string>();
  const char* name = cmd.c_str();
  const Vec3 at = vec3_of(command.at("at"));
  if (!near_the_part(in.mesh, at)) return input_error(fmt::format("'{}': the point {} is outside the part", name, point_text(at)));
  Expected<DualSheet> sheet = input_error("");
  if (cmd == "boundary_sheet") {
    const BoundaryProjectionResult nearest = in.projector.project_on_boundary(at);
    if (!nearest.face.valid()) return input_error("'boundary_sheet': the model has no boundary faces");
    BoundarySheetChoice choice;
    if (command.contains("surfaces"))
      for (const auto& s : command.at("surfaces")) choice.surfaces.push_back(SurfaceId(s.get<std::uint32_t>()));
    if (command.contains("offset")) choice.offset = command.at("offset").get<double>();
    if (command.contains("follow_smooth")) choice.follow_smooth = command.at("follow_smooth").get<bool>();
    sheet = trace_boundary_sheet(in.mesh, in.geometry, in.field, in.singularities, nearest.face, in.options, choice);
  } else if (cmd == "plane_sheet") {
    const Vec3 normal = vec3_of(command.at("normal"));
    if (!(norm(normal) > 0)) return input_error("'plane_sheet': 'normal' must not be the zero vector");
    if (!in.locator.inside(at))
      return input_error(fmt::format("'plane_sheet': the point {} is outside the part", point_text(at)));
    sheet = trace_plane_sheet(in.mesh, in.field, in.singularities, in.locator, at, normal, in.options);
  } else if (cmd == "sheet") {
    const Vec3 dir = vec3_of(command.at("dir"));
    if (!(norm(dir) > 0)) return input_error("'sheet': 'dir' must not be the zero vector");
    if (!in.locator.inside(at)) return input_error(fmt::format("'sheet': the point {} is outside the part", point_text(at)));
    // Through the picked point itself (not its tet's centre): the journal's points are the sheet's.
    if (command.contains("snap"))
      sheet = trace_sheet_snapped(in.mesh, in.field, in.singularities, in.locator, at, dir, command.at("snap").get<double>(),
                                  in.options);
    else
      sheet = trace_sheet(in.mesh, in.field, in.singularities, in.locator, at, dir, in.options);
  } else {
    return input_error(fmt::format("'{}' traces no sheet", name));
  }
  if (!sheet) return Error{sheet.error().kind, fmt::format("'{}' at {}: {}", name, point_text(at), sheet.error().message)};
  return sheet;
}

}  // namespace dualblock
