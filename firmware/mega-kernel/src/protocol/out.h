// Reply and event output: small formatters writing straight to one port or to both.
#pragma once

#include <stdint.h>

#include "board/serial.h"

namespace redarm {
namespace proto {

constexpr uint8_t kToBoth = 0xFF;  // events go to both command ports

class Out {
 public:
  explicit Out(uint8_t port) : port_(port) {}
  Out& str(const char* s);    // RAM string
  Out& pstr(const char* s);   // flash string (RA_PSTR)
  Out& ch(char c);
  Out& u32(uint32_t v);
  Out& i32(int32_t v);
  Out& hex8(uint8_t v);       // two hex digits
  Out& fixed(float v, uint8_t decimals);  // 0 to 4 decimals; NaN, inf, beyond 2e9: "nan"
  Out& key(const char* pkey); // " KEY:" from a flash string, e.g. RA_PSTR(" X:")
  Out& end() { return ch('\n'); }
  uint8_t port() const { return port_; }

 private:
  void put(const uint8_t* b, uint8_t n);
  uint8_t port_;
};

}  // namespace proto
}  // namespace redarm
