#include "platform/yosys_synth.hpp"

#include "platform/explore/process_pool.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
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

namespace {

// Yosys's script for <module>.v in the folder it runs in: its statistics into `stat`.
std::string synth_script(const std::string& module) {
  return "read_verilog " + module + ".v\n" + "synth_xilinx -family xcup -top " + module + "\n" +
         "tee -q -o synth_" + module + ".json stat -json\n";
}

// FNV-1a, 64 bits: a cache key, not a defence (a hit also compares the Verilog itself).
std::uint64_t fnv1a(const std::string& text, std::uint64_t h = 0xcbf29ce484222325ull) {
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string read_whole(const std::string& path, bool& ok) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  ok = static_cast<bool>(in) || in.eof();
  return ss.str();
}

}  // namespace

std::string default_synth_cache_dir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg) return std::string(xdg) + "/rheosim/synth";
  const char* home = std::getenv("HOME");
  if (home && *home) return std::string(home) + "/.cache/rheosim/synth";
  throw std::runtime_error(
      "no folder for the synthesis cache: neither XDG_CACHE_HOME nor HOME is set (use "
      "--synth-cache DIR)");
}

std::string synthesis_key(const std::string& yosys, const std::string& module,
                          const std::string& verilog) {
  // The tool as installed: the executable behind any link, and the ABC it maps with (its
  // sibling yosys-abc), each by path, size and time, so that an upgrade is a new key.
  namespace fs = std::filesystem;
  std::string tool;
  auto describe = [&tool](const std::string& path) {
    std::error_code ec;
    const fs::path real = fs::canonical(path, ec);
    const std::string name = ec ? path : real.string();
    tool += name;
    struct stat st {};
    if (::stat(name.c_str(), &st) == 0)
      tool += " " + std::to_string(st.st_size) + " " + std::to_string(st.st_mtime);
    tool += "\n";
    return ec ? fs::path(path) : real;
  };
  const fs::path real = describe(yosys);
  describe((real.parent_path() / "yosys-abc").string());
  std::uint64_t h = fnv1a(tool);
  h = fnv1a(synth_script(module), h);
  h = fnv1a(verilog, h);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return module + "-" + hex;
}

CachedSynthesis synthesize_cached(const std::string& yosys, const std::string& cache_dir,
                                  const std::string& module, const std::string& verilog) {
  namespace fs = std::filesystem;
  CachedSynthesis out;
  out.key = synthesis_key(yosys, module, verilog);
  out.dir = cache_dir + "/" + out.key;
  const std::string stat = "synth_" + module + ".json";
  {
    bool ok_v = false, ok_s = false;
    const std::string cached_v = read_whole(out.dir + "/" + module + ".v", ok_v);
    const std::string cached_stat = read_whole(out.dir + "/" + stat, ok_s);
    if (ok_v && ok_s && cached_v == verilog && !cached_stat.empty()) {
      try {
        const nlohmann::json j = nlohmann::json::parse(cached_stat, nullptr, false);
        out.counts = parse_yosys_stat(j, out.dir + "/" + stat);
        out.reused = true;
        return out;
      } catch (const std::runtime_error&) {
        // A damaged entry is synthesized again.
      }
    }
  }
  std::error_code ec;
  fs::create_directories(cache_dir, ec);
  if (ec)
    throw std::runtime_error("synthesis cache '" + cache_dir +
                             "': cannot create it: " + ec.message());
  static std::atomic<unsigned> serial{0};
  const std::string work = cache_dir + "/.tmp-" + out.key + "-" + std::to_string(::getpid()) + "-" +
                           std::to_string(serial++);
  fs::remove_all(work, ec);
  if (!fs::create_directory(work, ec) || ec)
    throw std::runtime_error("synthesis cache '" + cache_dir + "': cannot create '" + work +
                             "': " + (ec ? ec.message() : std::string("it exists")));
  try {
    {
      std::ofstream v(work + "/" + module + ".v");
      v << verilog;
      v.close();  // flushed before it is checked: a full disk shows here
      if (v.fail()) throw std::runtime_error("cannot write '" + work + "/" + module + ".v'");
    }
    out.counts = synthesize_module(yosys, work, module);
  } catch (...) {
    fs::remove_all(work, ec);
    throw;
  }
  // An entry that appeared meanwhile (another process) or a stale one is replaced whole.
  fs::remove_all(out.dir, ec);
  fs::rename(work, out.dir, ec);
  if (ec) {
    fs::remove_all(work, ec);
    if (!fs::exists(out.dir + "/" + stat))
      throw std::runtime_error("synthesis cache '" + cache_dir + "': cannot make the entry '" +
                               out.dir + "'");
  }
  return out;
}

SynthCounts synthesize_module(const std::string& yosys, const std::string& dir,
                              const std::string& module) {
  const std::string script = "synth_" + module + ".ys", stat = "synth_" + module + ".json",
                    log = "synth_" + module + ".log";
  {
    std::ofstream s(dir + "/" + script);
    s << synth_script(module);
    s.close();
    if (s.fail()) throw std::runtime_error("cannot write '" + dir + "/" + script + "'");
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
