#pragma once

#include <string>
#include <vector>

namespace rheosim::explore {

// The figures a report of `command` ("run" or "golden") can have, as the dotted keys that become
// results.csv columns (flatten_report). An entry ending in ".*" stands for every key under
// that section, where the keys depend on the configuration (a mesh's groups, a fixed-point
// format's signal classes, the timing model's stall causes). Kept beside the reports' code by
// a test that flattens the reports of many configurations and finds every key here.
const std::vector<std::string>& report_columns(const std::string& command);

// Whether `column` is one of report_columns(command) or under one of its sections.
bool is_report_column(const std::string& command, const std::string& column);

}  // namespace rheosim::explore
