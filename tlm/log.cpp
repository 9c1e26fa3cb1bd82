#include "tlm/log.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace rheosim::tlmlib {

namespace {

LogSettings g_settings;

const char* const kLevelNames[] = {"error", "warning", "info", "verbose", "debug"};

bool parse_level(const std::string& text, LogLevel& level) {
  for (int l = 0; l < 5; ++l)
    if (text == kLevelNames[l]) {
      level = static_cast<LogLevel>(l);
      return true;
    }
  return false;
}

// The level an SC_INFO report of `verbosity` belongs to.
LogLevel level_of_verbosity(int verbosity) {
  if (verbosity <= sc_core::SC_MEDIUM) return LogLevel::info;
  if (verbosity <= sc_core::SC_HIGH) return LogLevel::verbose;
  return LogLevel::debug;
}

void print(const sc_core::sc_report& report, const char* level) {
  std::fprintf(stderr, "[%.12f s] %-7s %s: %s\n", sc_core::sc_time_stamp().to_seconds(), level,
               report.get_msg_type(), report.get_msg());
}

void handler(const sc_core::sc_report& report, const sc_core::sc_actions& actions) {
  const LogLevel wanted = g_settings.level_of(report.get_msg_type());
  // A message someone silenced (set_actions(..., SC_DO_NOTHING)) is not shown at any level.
  const bool shown = (actions & (sc_core::SC_DISPLAY | sc_core::SC_LOG)) != 0;
  switch (report.get_severity()) {
    case sc_core::SC_INFO: {
      const LogLevel level = level_of_verbosity(report.get_verbosity());
      if (shown && wanted >= level) print(report, to_string(level));
      return;
    }
    case sc_core::SC_WARNING:
      if (shown && wanted >= LogLevel::warning) print(report, "warning");
      return;
    default:
      // Errors and fatals as SystemC handles them (an error throws; the command reports it).
      sc_core::sc_report_handler::default_handler(report, actions);
  }
}

}  // namespace

int verbosity_of(LogLevel level) {
  switch (level) {
    case LogLevel::info:
      return sc_core::SC_MEDIUM;
    case LogLevel::verbose:
      return sc_core::SC_HIGH;
    case LogLevel::debug:
      return sc_core::SC_DEBUG;
    default:
      return sc_core::SC_NONE;
  }
}

const char* to_string(LogLevel level) {
  return kLevelNames[static_cast<int>(level)];
}

LogLevel LogSettings::level_of(const std::string& module) const {
  LogLevel found = level;
  std::size_t matched = 0;
  for (const auto& [name, l] : modules)
    if (name.size() >= matched && (module == name || (module.size() > name.size() &&
                                                      module.compare(0, name.size(), name) == 0 &&
                                                      module[name.size()] == '.'))) {
      found = l;
      matched = name.size();
    }
  return found;
}

LogLevel LogSettings::most_talkative() const {
  LogLevel most = level;
  for (const auto& [name, l] : modules)
    if (l > most) most = l;
  return most;
}

LogSettings parse_log_settings(const std::vector<std::string>& specs) {
  LogSettings s;
  for (const std::string& spec : specs) {
    const auto eq = spec.find('=');
    const std::string module = eq == std::string::npos ? "" : spec.substr(0, eq);
    const std::string text = eq == std::string::npos ? spec : spec.substr(eq + 1);
    LogLevel level{};
    if (!parse_level(text, level) || (eq != std::string::npos && module.empty()))
      throw std::invalid_argument(
          "--log '" + spec.substr(0, 200) +
          "': expected LEVEL or MODULE=LEVEL, LEVEL one of error, warning, info, verbose, debug");
    if (module.empty())
      s.level = level;
    else
      s.modules.emplace_back(module, level);
  }
  return s;
}

void install_log_handler(const LogSettings& settings) {
  g_settings = settings;
  sc_core::sc_report_handler::set_verbosity_level(verbosity_of(settings.most_talkative()));
  sc_core::sc_report_handler::set_handler(handler);
}

namespace {

void collect_names(const std::vector<sc_core::sc_object*>& objects,
                   std::vector<std::string>& names) {
  for (const sc_core::sc_object* o : objects) {
    names.emplace_back(o->name());
    collect_names(o->get_child_objects(), names);
  }
}

}  // namespace

std::vector<std::string> unknown_log_modules() {
  std::vector<std::string> names;
  collect_names(sc_core::sc_get_top_level_objects(), names);
  std::vector<std::string> unknown;
  for (const auto& [module, level] : g_settings.modules) {
    const bool known = std::any_of(names.begin(), names.end(), [&](const std::string& n) {
      return n == module || (n.size() > module.size() && n.compare(0, module.size(), module) == 0 &&
                             n[module.size()] == '.');
    });
    if (!known) unknown.push_back(module);
  }
  return unknown;
}

}  // namespace rheosim::tlmlib
