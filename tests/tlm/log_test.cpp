// The log handler: a message shown at the level asked for, unless it was silenced.

#include "tlm/log.hpp"

#include <string>

#include <gtest/gtest.h>
#include <systemc>

namespace rheosim::tlmlib {
namespace {

std::string logged(const char* type, sc_core::sc_severity severity) {
  ::testing::internal::CaptureStderr();
  if (severity == sc_core::SC_INFO)
    SC_REPORT_INFO_VERB(type, "a message", sc_core::SC_MEDIUM);
  else
    SC_REPORT_WARNING(type, "a message");
  return ::testing::internal::GetCapturedStderr();
}

// SC_DO_NOTHING (as SystemC's own chatter is silenced) holds at --log info too; other
// messages of the same severity are still shown.
TEST(Log, ASilencedMessageIsNotShownAtAnyLevel) {
  LogSettings settings;
  settings.level = LogLevel::debug;
  install_log_handler(settings);
  for (const sc_core::sc_severity severity : {sc_core::SC_INFO, sc_core::SC_WARNING}) {
    sc_core::sc_report_handler::set_actions("test/silenced", severity, sc_core::SC_DO_NOTHING);
    EXPECT_EQ(logged("test/silenced", severity), "") << severity;
    const std::string shown = logged("test/spoken", severity);
    EXPECT_NE(shown.find("test/spoken: a message"), std::string::npos) << shown;
  }
}

}  // namespace
}  // namespace rheosim::tlmlib
