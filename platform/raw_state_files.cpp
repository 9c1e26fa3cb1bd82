#include "platform/raw_state_files.hpp"

#include <stdexcept>

#include "sw/io/output_file.hpp"

namespace rheosim::platform {

std::string fixed_hex(std::int64_t raw, const hw::FixedFormat& format) {
  const int width = format.width();
  const std::uint64_t mask = width >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << width) - 1;
  const std::uint64_t bits = static_cast<std::uint64_t>(raw) & mask;
  static const char kDigits[] = "0123456789abcdef";
  std::string out((width + 3) / 4, '0');
  for (std::size_t d = 0; d < out.size(); ++d)
    out[out.size() - 1 - d] = kDigits[(bits >> (4 * d)) & 0xf];
  return out;
}

void write_element_order_csv(const std::string& path, const std::vector<std::uint32_t>& order) {
  AtomicFileWriter file(path);
  std::string out = "table_position,element\n";
  for (std::size_t p = 0; p < order.size(); ++p)
    out += std::to_string(p) + ',' + std::to_string(order[p]) + '\n';
  file.write(out);
  file.commit();
}

void write_nodes_raw_csv(const std::string& path, const hw::FixedRawState& s) {
  AtomicFileWriter file(path);
  std::string out = "node,x,y,z,vx,vy,vz,fx,fy,fz\n";
  const std::size_t points = s.x.size() / 3;
  for (std::size_t i = 0; i < points; ++i) {
    out += std::to_string(i);
    for (int c = 0; c < 3; ++c)
      out += ',' + fixed_hex(s.x[3 * i + c], s.x_format);
    for (int c = 0; c < 3; ++c)
      out += ',' + fixed_hex(s.v[3 * i + c], s.v_format);
    for (int c = 0; c < 3; ++c)
      out += ',' + fixed_hex(s.sums[3 * i + c], s.sums_format);
    out += '\n';
    if (out.size() > (1u << 20)) file.write(out), out.clear();
  }
  file.write(out);
  file.commit();
}

void write_elements_raw_csv(const std::string& path, const hw::FixedRawState& s,
                            const std::vector<std::uint32_t>& order) {
  const std::size_t elements = s.damper_length.size();
  if (order.size() != elements || s.damper_rate.size() != elements)
    throw std::logic_error("raw state: " + std::to_string(elements) + " damper words for " +
                           std::to_string(order.size()) + " table positions");
  std::vector<std::uint32_t> position_of(elements);
  for (std::size_t p = 0; p < elements; ++p)
    position_of.at(order[p]) = static_cast<std::uint32_t>(p);
  AtomicFileWriter file(path);
  std::string out = "element,table_position,damper_length,damper_rate\n";
  for (std::size_t k = 0; k < elements; ++k) {
    const std::uint32_t p = position_of[k];
    out += std::to_string(k) + ',' + std::to_string(p) + ',' +
           fixed_hex(s.damper_length[p], s.damper_length_format) + ',' +
           fixed_hex(s.damper_rate[p], s.damper_rate_format) + '\n';
    if (out.size() > (1u << 20)) file.write(out), out.clear();
  }
  file.write(out);
  file.commit();
}

nlohmann::json raw_state_formats(const hw::FixedRawState& s) {
  nlohmann::json f;
  for (const char* c : {"x", "y", "z"})
    f[c] = s.x_format.to_string();
  for (const char* c : {"vx", "vy", "vz"})
    f[c] = s.v_format.to_string();
  for (const char* c : {"fx", "fy", "fz"})
    f[c] = s.sums_format.to_string();
  f["damper_length"] = s.damper_length_format.to_string();
  f["damper_rate"] = s.damper_rate_format.to_string();
  return f;
}

}  // namespace rheosim::platform
