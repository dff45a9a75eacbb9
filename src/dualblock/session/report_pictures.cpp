#include "dualblock/session/report_pictures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <numeric>

#include <fmt/format.h>

#include "dualblock/hex/hex_quality.h"
#include "dualblock/session/session.h"

namespace dualblock {

namespace {

struct Rgb {
  double r = 0, g = 0, b = 0;  // 0..255
};

// A planar polygon of the surface (3 or 4 corners), outward unit normal.
struct Face {
  std::array<Vec3, 4> corners{};
  int count = 4;
  Vec3 normal{};
  Rgb colour;
};

struct Line {
  std::vector<Vec3> points;
  const char* colour = "#000";
};

Vec3 unit(const Vec3& v) {
  const double n = std::sqrt(dot(v, v));
  return n > 0 ? (1.0 / n) * v : Vec3{0, 0, 0};
}

// The two standard views: from (+1, -1, +1) (front, right, above) and from the opposite side;
// z is up in both.
struct View {
  Vec3 towards_viewer, right, up;
  const char* label;
};
std::array<View, 2> standard_views() {
  std::array<View, 2> views;
  const Vec3 z{0, 0, 1};
  const Vec3 d[2] = {unit({1, -1, 1}), unit({-1, 1, -1})};
  const char* labels[2] = {"seen from +x \xe2\x88\x92y +z", "seen from \xe2\x88\x92x +y \xe2\x88\x92z"};
  for (int k = 0; k < 2; ++k) {
    const Vec3 right = unit(cross(z, d[k]));
    views[k] = {d[k], right, unit(cross(d[k], right)), labels[k]};
  }
  return views;
}

std::string hex_colour(const Rgb& c) {
  const auto byte = [](double v) { return static_cast<int>(std::clamp(std::lround(v), 0L, 255L)); };
  return fmt::format("#{:02x}{:02x}{:02x}", byte(c.r), byte(c.g), byte(c.b));
}

// Spectral ramp over (0, 1] (0.3 orange-yellow: the usual "poor" threshold; 1 blue).
Rgb quality_colour(double sj) {
  if (sj >= kDegenerateScaledJacobian) return {128, 128, 128};
  if (sj <= 0) return {200, 20, 30};
  struct Stop {
    double at;
    Rgb c;
  };
  static const Stop stops[] = {{0.0, {244, 109, 67}}, {0.3, {254, 224, 139}}, {0.6, {171, 221, 164}}, {1.0, {50, 136, 189}}};
  sj = std::min(sj, 1.0);
  for (int k = 1; k < 4; ++k)
    if (sj <= stops[k].at) {
      const double t = (sj - stops[k - 1].at) / (stops[k].at - stops[k - 1].at);
      const Rgb &a = stops[k - 1].c, &b = stops[k].c;
      return {a.r + t * (b.r - a.r), a.g + t * (b.g - a.g), a.b + t * (b.b - a.b)};
    }
  return stops[3].c;
}

// Distinct colours for neighbouring block ids (golden-angle hues, pastel).
Rgb block_colour(std::uint32_t block) {
  const double h = std::fmod(block * 137.508, 360.0) / 60.0, s = 0.55, l = 0.62;
  const double c = (1 - std::abs(2 * l - 1)) * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = l - c / 2;
  const int i = static_cast<int>(h) % 6;
  const double rgb[6][3] = {{c, x, 0}, {x, c, 0}, {0, c, x}, {0, x, c}, {x, 0, c}, {c, 0, x}};
  return {255 * (rgb[i][0] + m), 255 * (rgb[i][1] + m), 255 * (rgb[i][2] + m)};
}

struct Style {
  const char* stroke = "#333";
  double stroke_width = 0.4;
  double fill_opacity = 1.0;
  double stroke_opacity = 1.0;
};

// Both views side by side in one <svg>; `extra_height` pixels below them are left for `footer`.
Picture render(const std::vector<Face>& faces, const std::vector<Line>& lines, const Style& style,
               const ReportPictureOptions& options, const char* label, int extra_height, const std::string& footer) {
  Picture picture;
  if (faces.empty()) return picture;
  // One scale for both views: the bounding sphere of the corners fills the smaller side.
  Vec3 lo = faces[0].corners[0], hi = lo;
  for (const Face& f : faces)
    for (int k = 0; k < f.count; ++k)
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], f.corners[k][a]), hi[a] = std::max(hi[a], f.corners[k][a]);
  const Vec3 centre = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * std::sqrt(dot(hi - lo, hi - lo)), 1e-300);
  const int w = options.width, h = options.height;
  const double scale = 0.47 * std::min(w, h) / radius;
  const auto views = standard_views();

  std::string& out = picture.svg;
  out.reserve(faces.size() * 80 + 4096);
  auto it = std::back_inserter(out);
  fmt::format_to(it,
                 "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
                 "role=\"img\" aria-label=\"{}\">\n",
                 2 * w, h + extra_height, 2 * w, h + extra_height, label);
  std::vector<std::pair<double, std::uint32_t>> order;
  for (int v = 0; v < 2; ++v) {
    const View& view = views[v];
    const double x0 = v * w + 0.5 * w, y0 = 0.5 * h;
    const auto project = [&](const Vec3& p, double& x, double& y) {
      const Vec3 q = p - centre;
      x = x0 + scale * dot(q, view.right);
      y = y0 - scale * dot(q, view.up);
    };
    // A face goes to the view it faces; edge-on faces to the second one (each face drawn once).
    order.clear();
    for (std::uint32_t i = 0; i < faces.size(); ++i) {
      const double facing = dot(faces[i].normal, views[0].towards_viewer);
      if ((v == 0) != (facing > 0)) continue;
      Vec3 c{0, 0, 0};
      for (int k = 0; k < faces[i].count; ++k) c = c + faces[i].corners[k];
      order.push_back({dot(c, view.towards_viewer) / faces[i].count, i});
    }
    std::sort(order.begin(), order.end());  // far to near; ties by index: deterministic
    fmt::format_to(it, "<g class=\"view\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\"{}{}>\n",
                   style.stroke, style.stroke_width,
                   style.fill_opacity < 1 ? fmt::format(" fill-opacity=\"{}\"", style.fill_opacity) : std::string(),
                   style.stroke_opacity < 1 ? fmt::format(" stroke-opacity=\"{}\"", style.stroke_opacity) : std::string());
    for (const auto& [depth, i] : order) {
      const Face& f = faces[i];
      const double shade = 0.35 + 0.65 * std::abs(dot(f.normal, view.towards_viewer));
      out += "<polygon points=\"";
      for (int k = 0; k < f.count; ++k) {
        double x, y;
        project(f.corners[k], x, y);
        fmt::format_to(it, "{}{:.1f},{:.1f}", k ? " " : "", x, y);
      }
      fmt::format_to(it, "\" fill=\"{}\"/>\n", hex_colour({f.colour.r * shade, f.colour.g * shade, f.colour.b * shade}));
      ++picture.polygons;
    }
    out += "</g>\n";
    for (const Line& line : lines) {
      if (line.points.size() < 2) continue;
      fmt::format_to(it, "<polyline class=\"singular\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\" points=\"", line.colour);
      for (std::size_t k = 0; k < line.points.size(); ++k) {
        double x, y;
        project(line.points[k], x, y);
        fmt::format_to(it, "{}{:.1f},{:.1f}", k ? " " : "", x, y);
      }
      out += "\"/>\n";
      ++picture.polylines;
    }
    fmt::format_to(it, "<text x=\"{}\" y=\"{}\" font-size=\"12\" fill=\"#555\">{}</text>\n", v * w + 6, h - 6, view.label);
  }
  out += footer;
  out += "</svg>\n";
  return picture;
}

Vec3 quad_normal(const std::array<Vec3, 4>& p) { return unit(cross(p[2] - p[0], p[3] - p[1])); }

// The colour ramp of draw_hex_picture, under the views.
std::string quality_legend(int top, bool degenerate) {
  std::string out = fmt::format("<g class=\"legend\" font-size=\"12\"><text x=\"8\" y=\"{}\">scaled Jacobian</text>\n", top + 15);
  const int x0 = 120, bar = 24;
  fmt::format_to(std::back_inserter(out), "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"14\" fill=\"{}\"/>"
                 "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">\xe2\x89\xa4 0</text>\n",
                 x0, top + 4, bar, hex_colour(quality_colour(0)), x0 + bar / 2, top + 32);
  for (int k = 0; k < 10; ++k) {
    const double sj = 0.05 + 0.1 * k;
    fmt::format_to(std::back_inserter(out), "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"14\" fill=\"{}\"/>\n",
                   x0 + bar + 8 + k * bar, top + 4, bar, hex_colour(quality_colour(sj)));
  }
  for (int k = 0; k <= 4; ++k)
    fmt::format_to(std::back_inserter(out), "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{:.2g}</text>\n",
                   x0 + bar + 8 + k * (10 * bar / 4), top + 32, 0.25 * k);
  if (degenerate)
    fmt::format_to(std::back_inserter(out), "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"14\" fill=\"#808080\"/>"
                   "<text x=\"{}\" y=\"{}\">degenerate</text>\n",
                   x0 + 12 * bar + 24, top + 4, bar, x0 + 13 * bar + 28, top + 15);
  return out + "</g>\n";
}

}  // namespace

Picture draw_blocks_picture(const BlockStructure& blocks, const TetMesh* mesh, const SingularityGraph* singularities,
                            const ReportPictureOptions& options) {
  std::vector<Face> faces;
  for (const BlockFace& bf : blocks.faces) {
    if (bf.blocks[1] != kInvalidIndex || bf.blocks[0] >= blocks.blocks.size()) continue;
    Face f;
    for (int k = 0; k < 4; ++k) f.corners[k] = blocks.nodes[bf.nodes[k]].position;
    Vec3 face_centre{0, 0, 0}, block_centre{0, 0, 0};
    for (const Vec3& p : f.corners) face_centre = face_centre + 0.25 * p;
    for (std::uint32_t n : blocks.blocks[bf.blocks[0]].nodes) block_centre = block_centre + 0.125 * blocks.nodes[n].position;
    f.normal = quad_normal(f.corners);
    // Faces keep their first block's order, which may point in: outward is away from the block.
    if (dot(f.normal, face_centre - block_centre) < 0) f.normal = -1.0 * f.normal;
    f.colour = block_colour(bf.blocks[0]);
    faces.push_back(f);
  }
  std::vector<Line> lines;
  if (mesh && singularities)
    for (const SingularLine& l : singularities->lines) {
      Line line;
      line.colour = l.valence == 3 ? "#c0392b" : l.valence == 5 ? "#1f4e9c" : "#7d3c98";
      line.points.push_back(l.ends[0].position);
      for (TetId t : l.tets)
        if (t.index() < mesh->num_tets()) line.points.push_back(mesh->tet_centroid(t));
      line.points.push_back(l.ends[1].position);
      lines.push_back(std::move(line));
    }
  const int top = options.height + 4;
  const std::string footer = fmt::format(
      "<g class=\"legend\" font-size=\"12\"><text x=\"8\" y=\"{}\">{} blocks, {} boundary faces; singular lines:</text>"
      "<line x1=\"330\" y1=\"{}\" x2=\"360\" y2=\"{}\" stroke=\"#c0392b\" stroke-width=\"2\"/><text x=\"366\" y=\"{}\">valence 3</text>"
      "<line x1=\"440\" y1=\"{}\" x2=\"470\" y2=\"{}\" stroke=\"#1f4e9c\" stroke-width=\"2\"/><text x=\"476\" y=\"{}\">valence 5</text>"
      "<line x1=\"550\" y1=\"{}\" x2=\"580\" y2=\"{}\" stroke=\"#7d3c98\" stroke-width=\"2\"/><text x=\"586\" y=\"{}\">other</text></g>\n",
      top + 15, blocks.blocks.size(), faces.size(), top + 11, top + 11, top + 15, top + 11, top + 11, top + 15, top + 11,
      top + 11, top + 15);
  return render(faces, lines, {"#222", 0.8, 0.6}, options, "block structure", 26, footer);
}

Picture draw_hex_picture(const HexMesh& mesh, const std::vector<double>& scaled_jacobian, const ReportPictureOptions& options) {
  Picture picture;
  if (mesh.boundary.empty()) return picture;
  if (mesh.boundary.size() > options.max_quads) {
    picture.svg = fmt::format(
        "<p>The hex mesh has {} boundary quads, more than the {} a report draws: open the exported mesh in ParaView.</p>\n",
        mesh.boundary.size(), options.max_quads);
    return picture;
  }
  std::vector<Face> faces;
  faces.reserve(mesh.boundary.size());
  bool degenerate = false;
  for (const BoundaryQuad& q : mesh.boundary) {
    Face f;
    for (int k = 0; k < 4; ++k) f.corners[k] = mesh.points[q.nodes[k]];
    f.normal = quad_normal(f.corners);
    const double sj = q.hex < scaled_jacobian.size() ? scaled_jacobian[q.hex] : 1.0;
    degenerate = degenerate || sj >= kDegenerateScaledJacobian;
    f.colour = quality_colour(sj);
    faces.push_back(f);
  }
  // Edges drawn only while the quads stay larger than a few pixels.
  const Style style{faces.size() <= 20000 ? "#000" : "none", 0.3, 1.0, 0.3};
  return render(faces, {}, style, options, "hex mesh coloured by scaled Jacobian", 40,
                quality_legend(options.height + 2, degenerate));
}

ReportPictures draw_report_pictures(const SessionState& state, const ReportPictureOptions& options) {
  ReportPictures pictures;
  if (state.blocks)
    pictures.blocks = draw_blocks_picture(state.blocks->blocks, state.model ? &state.model->mesh : nullptr,
                                          state.frames ? &state.frames->singularities : nullptr, options);
  if (state.hex) pictures.hex = draw_hex_picture(state.hex->mesh, state.hex->quality.scaled_jacobian, options);
  return pictures;
}

}  // namespace dualblock
