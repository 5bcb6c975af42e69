// Wi-Fi mode and LED: station mode when configured, falling back to the WPA2 access point after
// a timeout; the AP is never started open. Pure logic: the glue does what actions() says.
#pragma once
#include <stdint.h>

namespace redarm {
namespace d1 {

class WifiMachine {
 public:
  enum State : uint8_t { kOff, kStaConnecting, kStaUp, kApUp, kApFailed };
  enum Action : uint8_t { kNothing, kStartSta, kStartAp, kRetryAp };
  static constexpr uint32_t kStaTimeoutMs = 20000;  // peers: 15-20 s, then the AP
  static constexpr uint32_t kApRetryMs = 5000;

  // sta_configured: settings have a station SSID.
  void begin(bool sta_configured, uint32_t now_ms);
  // Inputs each loop; returns what the glue must do now (at most one action per call).
  Action tick(uint32_t now_ms, bool sta_connected);
  // The result of a kStartAp / kRetryAp (WiFi.softAP's return value).
  void ap_started(bool ok, uint32_t now_ms);
  void set_clients(uint8_t n) { clients_ = n; }

  State state() const { return state_; }
  bool up() const { return state_ == kStaUp || state_ == kApUp; }
  // The Wi-Fi LED: on with a client, slow blink (1 Hz) when up and idle, fast blink (4 Hz)
  // while connecting, off when down.
  bool led_on(uint32_t now_ms) const;

 private:
  State state_ = kOff;
  uint32_t since_ms_ = 0;
  uint8_t clients_ = 0;
  bool pending_ = false;
};

}  // namespace d1
}  // namespace redarm
