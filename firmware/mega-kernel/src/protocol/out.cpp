// Output formatting without printf (avr-libc's float printf costs flash and RAM).
#include "protocol/out.h"

#include <math.h>

#include "board/pgm.h"

namespace redarm {
namespace proto {

void Out::put(const uint8_t* b, uint8_t n) {
  if (port_ == kToBoth) {
    board::serial_write(board::kPortUsb, b, n);
    board::serial_write(board::kPortWifi, b, n);
  } else {
    board::serial_write((board::Port)port_, b, n);
  }
}

Out& Out::ch(char c) {
  uint8_t b = (uint8_t)c;
  put(&b, 1);
  return *this;
}

Out& Out::str(const char* s) {
  const char* e = s;
  while (*e) ++e;
  while (s < e) {
    uint8_t n = (uint8_t)((e - s) > 64 ? 64 : (e - s));
    put((const uint8_t*)s, n);
    s += n;
  }
  return *this;
}

Out& Out::pstr(const char* s) {
  uint8_t buf[32];
  uint8_t n = 0;
  for (;;) {
    char c = (char)ra_pgm_byte(s++);
    if (!c) break;
    buf[n++] = (uint8_t)c;
    if (n == sizeof(buf)) {
      put(buf, n);
      n = 0;
    }
  }
  if (n) put(buf, n);
  return *this;
}

Out& Out::key(const char* pkey) { return pstr(pkey); }

Out& Out::u32(uint32_t v) {
  uint8_t buf[10];
  uint8_t n = 0;
  do {
    buf[sizeof(buf) - 1 - n++] = (uint8_t)('0' + v % 10);
    v /= 10;
  } while (v);
  put(buf + sizeof(buf) - n, n);
  return *this;
}

Out& Out::i32(int32_t v) {
  if (v < 0) {
    ch('-');
    return u32((uint32_t)(-(v + 1)) + 1);
  }
  return u32((uint32_t)v);
}

Out& Out::hex8(uint8_t v) {
  static const char kHex[] = "0123456789ABCDEF";
  uint8_t b[2] = {(uint8_t)kHex[v >> 4], (uint8_t)kHex[v & 15]};
  put(b, 2);
  return *this;
}

Out& Out::fixed(float v, uint8_t decimals) {
  if (isnan(v) || isinf(v) || v > 2.0e9f || v < -2.0e9f) return str("nan");
  uint32_t scale = 1;
  for (uint8_t i = 0; i < decimals; ++i) scale *= 10;
  bool neg = v < 0;
  float a = neg ? -v : v;
  uint32_t whole = (uint32_t)a;
  uint32_t frac = (uint32_t)((a - (float)whole) * (float)scale + 0.5f);
  if (frac >= scale) {
    ++whole;
    frac -= scale;
  }
  if (neg && (whole || frac)) ch('-');
  u32(whole);
  if (decimals) {
    ch('.');
    uint8_t buf[9];
    for (int8_t i = (int8_t)decimals - 1; i >= 0; --i) {
      buf[i] = (uint8_t)('0' + frac % 10);
      frac /= 10;
    }
    put(buf, decimals);
  }
  return *this;
}

}  // namespace proto
}  // namespace redarm
