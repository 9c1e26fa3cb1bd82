#include "sw/device/device_abi.hpp"

namespace rheosim::device {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::none:
      return "no error";
    case ErrorCode::bus_error:
      return "bus error during DMA";
    case ErrorCode::element_collapsed:
      return "element collapsed";
    case ErrorCode::non_finite:
      return "non-finite state";
    case ErrorCode::damper_out_of_range:
      return "damper length left (0, l) or stopped being finite";
    case ErrorCode::bad_configuration:
      return "bad configuration";
    case ErrorCode::bad_command:
      return "bad command";
    case ErrorCode::fixed_overflow:
      return "fixed-point overflow";
  }
  return "unknown error";
}

const char* to_string(FixedSignal signal) {
  static const char* const names[kFixedSignalCount] = {
      "position", "velocity", "damper_length", "force", "accumulator", "material", "intermediate"};
  const auto s = static_cast<std::uint32_t>(signal);
  return s < kFixedSignalCount ? names[s] : "unknown signal";
}

const char* to_string(ErrorSubject subject) {
  switch (subject) {
    case ErrorSubject::point:
      return "point";
    case ErrorSubject::element:
      return "element";
    case ErrorSubject::material:
      return "material";
  }
  return "unknown";
}

}  // namespace rheosim::device
