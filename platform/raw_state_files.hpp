#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hw/datapath/datapath.hpp"

namespace rheosim::platform {

// A raw fixed-point word as the RTL holds it: two's complement in the format's width, in
// lowercase hex of ceil(width / 4) digits without prefix ($readmemh reads it as it is).
std::string fixed_hex(std::int64_t raw, const hw::FixedFormat& format);

// element_order.csv: table_position,element, the device's element table (the host's colored
// or input order) as scenario element indices.
void write_element_order_csv(const std::string& path, const std::vector<std::uint32_t>& order);

// nodes_final_raw.csv (node,x,y,z,vx,vy,vz,fx,fy,fz) and elements_final_raw.csv
// (element,table_position,damper_length,damper_rate): the datapath's words in hex, elements in
// scenario order as elements_final.csv; `order` maps table position to scenario element.
void write_nodes_raw_csv(const std::string& path, const hw::FixedRawState& state);
void write_elements_raw_csv(const std::string& path, const hw::FixedRawState& state,
                            const std::vector<std::uint32_t>& order);

// The files' formats for report.json: {"x": "Q8.52", ...} by column.
nlohmann::json raw_state_formats(const hw::FixedRawState& state);

}  // namespace rheosim::platform
