#pragma once
// report.html: one self-contained page (no script, no external file) of a session report.
#include <string>

#include <nlohmann/json.hpp>

namespace dualblock {

// The model, the counts per stage, the validity result with each violation, the timings and the
// scaled-Jacobian histogram as an inline SVG bar chart. `report` has the keys of docs/journal.md;
// stages that did not run are left out. Text from the report is HTML-escaped.
std::string format_report_html(const nlohmann::json& report, const std::string& title);

struct SessionState;
// The same page with pictures of the session's stages (session/report_pictures.h) when `state` is
// not null: the block structure, the hex mesh coloured by scaled Jacobian and the singular lines.
std::string format_report_html(const nlohmann::json& report, const std::string& title, const SessionState* state);

}  // namespace dualblock
