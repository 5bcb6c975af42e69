// Names of the reset causes (shared by the AVR and native boards).
#include "board/system.h"

namespace redarm {
namespace board {

const char* reset_cause_name(ResetCause c) {
  switch (c) {
    case kResetPower: return "power";
    case kResetExternal: return "external";
    case kResetBrownout: return "brownout";
    case kResetWatchdog: return "watchdog";
    default: return "unknown";
  }
}

}  // namespace board
}  // namespace redarm
