#include "dualblock/session/report_html.h"

#include <algorithm>

#include <fmt/format.h>

#include "dualblock/session/report_pictures.h"

namespace dualblock {

namespace {

using nlohmann::json;

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string text_of(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return fmt::format("{:.4g}", v.get<double>());
  return v.dump();
}

// A two-column table of the given keys of `object` that are present.
std::string key_table(const json& object, const std::vector<std::pair<std::string, std::string>>& rows) {
  std::string out = "<table>";
  for (const auto& [key, label] : rows)
    if (object.contains(key))
      out += fmt::format("<tr><th>{}</th><td>{}</td></tr>", escape(label), escape(text_of(object.at(key))));
  return out + "</table>\n";
}

std::string histogram_svg(const json& histogram) {
  const json& counts = histogram.at("counts");
  const double lo = histogram.value("lo", -1.0), hi = histogram.value("hi", 1.0);
  const std::size_t bins = counts.size();
  if (bins == 0) return "";
  std::uint64_t top = 1;
  for (const json& c : counts) top = std::max<std::uint64_t>(top, c.get<std::uint64_t>());
  const int width = 640, height = 240, left = 50, bottom = 30, top_margin = 10;
  const double bar = static_cast<double>(width - left - 10) / static_cast<double>(bins);
  const double plot_h = height - bottom - top_margin;
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" role=\"img\" "
      "aria-label=\"scaled Jacobian histogram\">\n",
      width, height);
  svg += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#333\"/>\n", left, height - bottom,
                     width - 10, height - bottom);
  for (std::size_t b = 0; b < bins; ++b) {
    const auto count = counts[b].get<std::uint64_t>();
    const double h = plot_h * static_cast<double>(count) / static_cast<double>(top);
    const double x = left + bar * static_cast<double>(b);
    const double from = lo + (hi - lo) * static_cast<double>(b) / static_cast<double>(bins);
    const char* colour = from < 0 ? "#c0392b" : from < 0.3 ? "#e67e22" : "#2e86c1";
    svg += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\"><title>[{:.2f}, {:.2f}): "
        "{}</title></rect>\n",
        x + 1, height - bottom - h, bar - 2, h, colour, from, from + (hi - lo) / static_cast<double>(bins), count);
  }
  for (int k = 0; k <= 4; ++k) {
    const double value = lo + (hi - lo) * k / 4.0;
    const double x = left + (width - left - 10) * k / 4.0;
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\">{:.1f}</text>\n", x,
                       height - bottom + 16, value);
  }
  svg += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\" text-anchor=\"end\">{}</text>\n", left - 6,
                     top_margin + 10, top);
  svg += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\" text-anchor=\"end\">0</text>\n", left - 6,
                     height - bottom);
  return svg + "</svg>\n";
}

}  // namespace

std::string format_report_html(const json& report, const std::string& title) { return format_report_html(report, title, nullptr); }

std::string format_report_html(const json& report, const std::string& title, const SessionState* state) {
  const ReportPictures pictures = state ? draw_report_pictures(*state) : ReportPictures{};
  std::string out;
  out += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
  out += fmt::format("<title>{}</title>\n", escape(title));
  out +=
      "<style>body{font-family:system-ui,sans-serif;max-width:960px;margin:2em auto;color:#222}"
      "table{border-collapse:collapse;margin:.5em 0}th,td{padding:.2em .8em;border-bottom:1px solid #ddd;"
      "text-align:left}th{font-weight:600}.ok{color:#1e8449}.bad{color:#c0392b}h2{margin-top:1.5em}"
      "code{background:#f4f4f4;padding:0 .3em}figure.picture{margin:.5em 0}figure.picture svg{max-width:100%;height:auto}</style></head><body>\n";
  out += fmt::format("<h1>{}</h1>\n", escape(title));
  if (report.contains("error") && report.at("error").is_object()) {
    const json& e = report.at("error");
    const std::string where = e.contains("line") && e.at("line").is_number() ? fmt::format("line {}", e.at("line").get<std::size_t>()) : "the journal";
    out += fmt::format("<p class=\"bad\"><b>failed at {}</b>: {}</p>\n", escape(where),
                       escape(e.value("message", std::string())));
  }

  if (report.contains("model")) {
    out += "<h2>Model</h2>\n";
    json model = report.at("model");
    if (report.contains("mesh")) model.update(report.at("mesh"));
    if (report.contains("volume")) model["volume"] = report.at("volume");
    out += key_table(model, {{"path", "file"}, {"format", "format"}, {"tets", "tets"}, {"vertices", "vertices"},
                             {"boundary_faces", "boundary faces"}, {"volume", "volume"}});
    if (report.contains("geometry"))
      out += key_table(report.at("geometry"), {{"source", "geometry from"}, {"vertices", "geometric vertices"},
                                               {"curves", "curves"}, {"surfaces", "surfaces"}, {"volumes", "volumes"}});
  }
  if (report.contains("singularity")) {
    out += "<h2>Frame field and singularities</h2>\n";
    json f = report.at("singularity");
    if (report.contains("frame")) f.update(report.at("frame"));
    out += key_table(f, {{"source", "frame field"}, {"iterations", "iterations"}, {"alignment_deg_max", "alignment, max (deg)"},
                         {"lines", "singular lines"}, {"lines_3_5", "3-5 lines"}, {"points_interior", "interior points"},
                         {"points_boundary", "boundary points"}});
  }
  if (report.contains("sheets")) {
    out += "<h2>Sheets</h2>\n<table><tr><th>id</th><th>kind</th><th>tets</th><th>status</th><th>ms</th><th>stops</th></tr>\n";
    for (const json& s : report.at("sheets")) {
      std::string stops;
      for (const json& stop : s.value("stops", json::array())) stops += escape(stop.value("message", "")) + "<br>";
      for (const json& w : s.value("warnings", json::array())) stops += "warning: " + escape(w.get<std::string>()) + "<br>";
      out += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1f}</td><td>{}</td></tr>\n",
                         text_of(s.at("id")), escape(text_of(s.at("kind"))), text_of(s.at("tets")),
                         escape(text_of(s.at("status"))), s.value("time_ms", 0.0), stops);
    }
    out += "</table>\n";
  }
  if (report.contains("validity")) {
    const json& v = report.at("validity");
    const bool valid = v.value("valid", false);
    out += "<h2>Dual structure</h2>\n";
    out += fmt::format("<p class=\"{}\"><b>{}</b>: {} dual zones, {} dual nodes.</p>\n", valid ? "ok" : "bad",
                       valid ? "valid" : "invalid", text_of(v.at("dual_zones")), text_of(v.value("dual_nodes", json(0))));
    if (!v.at("violations").empty()) {
      out += "<table><tr><th>rule</th><th>what is wrong</th><th>at</th></tr>\n";
      for (const json& x : v.at("violations")) {
        const json& at = x.at("at");
        out += fmt::format("<tr><td>{}</td><td>{}</td><td>({:.4g}, {:.4g}, {:.4g})</td></tr>\n", text_of(x.at("rule")),
                           escape(x.at("message").get<std::string>()), at[0].get<double>(), at[1].get<double>(),
                           at[2].get<double>());
      }
      out += "</table>\n";
    }
  }
  if (report.contains("blocks")) {
    out += "<h2>Blocks</h2>\n";
    out += key_table(report.at("blocks"), {{"count", "blocks"}, {"nodes", "nodes"}, {"faces", "faces"},
                                           {"boundary_faces", "boundary faces"}, {"min_corner_jacobian", "min corner scaled Jacobian"},
                                           {"conforming", "conforming"}});
    if (!pictures.blocks.svg.empty()) out += "<figure class=\"picture\">\n" + pictures.blocks.svg + "</figure>\n";
  }
  if (report.contains("hex")) {
    const json& h = report.at("hex");
    out += "<h2>Hex mesh</h2>\n";
    out += key_table(h, {{"cells", "hexes"}, {"nodes", "nodes"}, {"min_scaled_jacobian", "min scaled Jacobian"},
                         {"mean_scaled_jacobian", "mean scaled Jacobian"}, {"inverted", "inverted hexes"},
                         {"max_boundary_distance", "max boundary distance"}});
    if (!pictures.hex.svg.empty()) out += "<figure class=\"picture\">\n" + pictures.hex.svg + "</figure>\n";
    if (h.contains("histogram")) {
      out += "<h3>Scaled Jacobian</h3>\n";
      out += histogram_svg(h.at("histogram"));
    }
  }
  if (report.contains("timings_s")) {
    out += "<h2>Timings</h2>\n<table>";
    for (const auto& [key, value] : report.at("timings_s").items())
      out += fmt::format("<tr><th>{}</th><td>{:.3f} s</td></tr>", escape(key), value.get<double>());
    out += "</table>\n";
  }
  if (report.contains("warnings") && !report.at("warnings").empty()) {
    out += "<h2>Warnings</h2>\n<ul>";
    for (const json& w : report.at("warnings")) out += "<li>" + escape(text_of(w)) + "</li>";
    out += "</ul>\n";
  }
  out += "</body></html>\n";
  return out;
}

}  // namespace dualblock
