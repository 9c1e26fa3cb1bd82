#pragma once

// Synthesis counts of the emitted RTL (platform/rtl_export.hpp) by Yosys's synth_xilinx for
// UltraScale+ (-family xcup, DSP48E2): the cells of one circuit by type and the totals a
// resource report needs. Yosys gives no Xilinx timing: the clock rests on the operator
// library (docs/rtl.md).

#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace rheosim::platform {

struct SynthCounts {
  std::map<std::string, std::uint64_t> cells;  // by type, as Yosys's stat -json gives them
  std::uint64_t lut = 0;                       // LUT1..LUT6
  std::uint64_t srl = 0;                       // SRL16E, SRLC32E (LUTs used as shift registers)
  std::uint64_t ff = 0;                        // FDRE, FDSE, FDCE, FDPE
  std::uint64_t carry = 0;  // CARRY8, or CARRY4 where this Yosys maps UltraScale+ carries so
  std::uint64_t dsp = 0;    // DSP48E2
  std::uint64_t bram = 0;   // RAMB18E2, RAMB36E2
  nlohmann::json to_json() const;
};

// The stat -json output of a synthesis, read; throws std::runtime_error naming `what`.
SynthCounts parse_yosys_stat(const nlohmann::json& stat, const std::string& what);

// Runs `yosys` (a path) in `dir` on <module>.v (written there by export_rtl) with a script it
// writes there itself (no user text reaches it: the file and module names are rheosim's), by
// fork and exec, and reads the counts. Throws std::runtime_error with Yosys's log tail when it
// fails.
SynthCounts synthesize_module(const std::string& yosys, const std::string& dir,
                              const std::string& module);

// The synthesis cache: one folder per design, named by its module and a hash of what decides
// the counts (the Verilog, the Yosys script, the yosys executable's path, size and time), holding
// the Verilog, Yosys's script, log and statistics. A design whose folder has its statistics and
// the same Verilog is not synthesized again. Entries are made in a temporary folder and renamed
// into place, so that a killed synthesis leaves no entry.
struct CachedSynthesis {
  SynthCounts counts;
  bool reused = false;  // found in the cache: no yosys ran
  std::string key;      // "<module>-<16 hex digits>"
  std::string dir;      // the entry
};
// $XDG_CACHE_HOME/rheosim/synth, else $HOME/.cache/rheosim/synth; throws std::runtime_error
// when neither is set.
std::string default_synth_cache_dir();
std::string synthesis_key(const std::string& yosys, const std::string& module,
                          const std::string& verilog);
// Reuses the entry for `verilog` under `cache_dir` (created when missing), or runs
// synthesize_module() into a new one. Throws std::runtime_error as synthesize_module() does,
// or naming the cache folder it cannot write.
CachedSynthesis synthesize_cached(const std::string& yosys, const std::string& cache_dir,
                                  const std::string& module, const std::string& verilog);

// The yosys executable on PATH, or "".
std::string find_on_path(const std::string& name);

}  // namespace rheosim::platform
