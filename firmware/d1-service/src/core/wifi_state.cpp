// Wi-Fi mode and LED state machine (see wifi_state.h).
#include "core/wifi_state.h"

namespace redarm {
namespace d1 {

void WifiMachine::begin(bool sta_configured, uint32_t now_ms) {
  state_ = sta_configured ? kStaConnecting : kOff;
  since_ms_ = now_ms;
  pending_ = true;
}

WifiMachine::Action WifiMachine::tick(uint32_t now_ms, bool sta_connected) {
  switch (state_) {
    case kOff:
      if (pending_) { pending_ = false; return kStartAp; }
      break;
    case kStaConnecting:
      if (pending_) { pending_ = false; return kStartSta; }
      if (sta_connected) { state_ = kStaUp; since_ms_ = now_ms; }
      else if (now_ms - since_ms_ >= kStaTimeoutMs) { state_ = kOff; return kStartAp; }
      break;
    case kStaUp:
      // A lost station link falls back to the AP after the same timeout.
      if (sta_connected) since_ms_ = now_ms;
      else if (now_ms - since_ms_ >= kStaTimeoutMs) { state_ = kOff; return kStartAp; }
      break;
    case kApUp:
      break;
    case kApFailed:
      if (now_ms - since_ms_ >= kApRetryMs) { since_ms_ = now_ms; return kRetryAp; }
      break;
  }
  return kNothing;
}

void WifiMachine::ap_started(bool ok, uint32_t now_ms) {
  state_ = ok ? kApUp : kApFailed;
  since_ms_ = now_ms;
}

bool WifiMachine::led_on(uint32_t now_ms) const {
  switch (state_) {
    case kStaUp:
    case kApUp:
      return clients_ > 0 ? true : (now_ms / 500) % 2 == 0;
    case kStaConnecting:
      return (now_ms / 125) % 2 == 0;
    default:
      return false;
  }
}

}  // namespace d1
}  // namespace redarm
