#include "sw/driver/device_abi.hpp"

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
  }
  return "unknown error";
}

}  // namespace rheosim::device
