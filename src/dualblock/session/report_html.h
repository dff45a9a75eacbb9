#pragma once
// report.html: one self-contained page (no script, no external file) of a session report.
#include <string>

#include <nlohmann/json.hpp>

namespace dualblock {

// The model, the counts per stage, the validity result with each violation, the timings and the
// scaled-Jacobian histogram as an inline SVG bar chart. `report` has the keys of docs/journal.md;
// stages that did not run are left out. Text from the report is HTML-escaped.
std::string format_report_html(const nlohmann::json& report, const std::string& title);

}  // namespace dualblock
