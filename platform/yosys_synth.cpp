#include "platform/yosys_synth.hpp"

#include "platform/explore/process_pool.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace rheosim::platform {

nlohmann::json SynthCounts::to_json() const {
  return {{"lut", lut}, {"srl", srl},   {"ff", ff},      {"carry", carry},
          {"dsp", dsp}, {"bram", bram}, {"cells", cells}};
}

SynthCounts parse_yosys_stat(const nlohmann::json& stat, const std::string& what) {
  if (!stat.is_object() || !stat.contains("design") ||
      !stat["design"].contains("num_cells_by_type"))
    throw std::runtime_error(what + ": no cell counts in Yosys's statistics");
  SynthCounts c;
  for (const auto& [type, n] : stat["design"]["num_cells_by_type"].items()) {
    const std::uint64_t count = n.get<std::uint64_t>();
    c.cells[type] = count;
    if (type.size() == 4 && type.rfind("LUT", 0) == 0) c.lut += count;
    if (type == "SRL16E" || type == "SRLC32E") c.srl += count;
    if (type == "FDRE" || type == "FDSE" || type == "FDCE" || type == "FDPE") c.ff += count;
    if (type == "CARRY8" || type == "CARRY4") c.carry += count;
    if (type == "DSP48E2") c.dsp += count;
    if (type == "RAMB18E2" || type == "RAMB36E2") c.bram += count;
  }
  return c;
}

std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  const std::string dirs = path ? path : "";
  std::size_t at = 0;
  while (at <= dirs.size()) {
    std::size_t end = dirs.find(':', at);
    if (end == std::string::npos) end = dirs.size();
    const std::string candidate = dirs.substr(at, end - at) + "/" + name;
    if (end > at && access(candidate.c_str(), X_OK) == 0) return candidate;
    at = end + 1;
  }
  return "";
}

SynthCounts synthesize_module(const std::string& yosys, const std::string& dir,
                              const std::string& module) {
  const std::string script = "synth_" + module + ".ys", stat = "synth_" + module + ".json",
                    log = "synth_" + module + ".log";
  {
    std::ofstream s(dir + "/" + script);
    s << "read_verilog " << module << ".v\n"
      << "synth_xilinx -family xcup -top " << module << "\n"
      << "tee -q -o " << stat << " stat -json\n";
    if (!s) throw std::runtime_error("cannot write '" + dir + "/" + script + "'");
  }
  // yosys reads the script and writes its files in `dir`; never through a shell.
  const int code = explore::run_process({yosys, "-q", "-s", script}, dir, dir + "/" + log);
  if (code != 0)
    throw std::runtime_error("yosys failed on " + module + ".v (exit code " + std::to_string(code) +
                             ", see " + dir + "/" + log +
                             "): " + explore::log_tail(dir + "/" + log, 10));
  std::ifstream in(dir + "/" + stat);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return parse_yosys_stat(j, dir + "/" + stat);
}

}  // namespace rheosim::platform
