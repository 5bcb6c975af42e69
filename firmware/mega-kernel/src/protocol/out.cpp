// Output formatting without printf (avr-libc's float printf costs flash and RAM).
#include "protocol/out.h"

#include <string.h>

#include "common/float_bits.h"

#include "board/pgm.h"

namespace redarm {
namespace proto {

namespace {

// 10^decimals for fixed(), as an integer and as a float (no conversion at run time).
const uint16_t kScale[5] RA_PROGMEM = {1, 10, 100, 1000, 10000};
const float kScaleF[5] RA_PROGMEM = {1.0f, 10.0f, 100.0f, 1000.0f, 10000.0f};

// Powers of ten from 10^9 to 10^4, 16-bit halves (the AVR's flash reads are by byte or word).
const uint16_t kPow10Halves[6][2] RA_PROGMEM = {{0xCA00, 0x3B9A}, {0xE100, 0x05F5},
                                               {0x9680, 0x0098}, {0x4240, 0x000F},
                                               {0x86A0, 0x0001}, {10000, 0}};

template <typename T>
inline void digit(T* v, T p, bool keep, uint8_t* buf, uint8_t* n) {
  uint8_t d = '0';
  while (*v >= p) {
    *v = (T)(*v - p);
    ++d;
  }
  if (*n || d != '0' || keep) buf[(*n)++] = d;
}

// The decimal digits of v, at least `width` (<= 5) of them (leading zeros), into buf (10
// bytes); returns how many. By subtracting powers of ten: libgcc's 32-bit division and
// remainder, twice a digit, cost about 650 cycles a digit on the AVR (a status line has about
// 60); below 65536 (nearly all) in 16 bits.
uint8_t decimal(uint32_t v, uint8_t width, uint8_t* buf) {
  uint8_t n = 0;
  if (v >= 65536u) {
    for (uint8_t i = 0; i < 6; ++i) {
      const uint32_t p = (uint32_t)ra_pgm_word(&kPow10Halves[i][0]) |
                         ((uint32_t)ra_pgm_word(&kPow10Halves[i][1]) << 16);
      digit<uint32_t>(&v, p, false, buf, &n);
    }
  }
  uint16_t w = (uint16_t)v;  // below 10^4 after the digits above, else below 65536
  if (!n) digit<uint16_t>(&w, 10000, width >= 5, buf, &n);
  digit<uint16_t>(&w, 1000, width >= 4, buf, &n);
  digit<uint16_t>(&w, 100, width >= 3, buf, &n);
  digit<uint16_t>(&w, 10, width >= 2, buf, &n);
  digit<uint16_t>(&w, 1, true, buf, &n);
  return n;
}

}  // namespace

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
  put(buf, decimal(v, 1, buf));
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
  // The tests on the float's bits (each float compare is a libgcc call on the AVR): |v| above
  // 2e9, infinity and NaN print as "nan"; -0 prints as 0.
  if (decimals > 4) decimals = 4;
  const uint32_t bits = float_bits(v), mag = bits & 0x7FFFFFFFu;
  if (mag > float_bits(2.0e9f)) return str("nan");
  float a;
  memcpy(&a, &mag, sizeof(a));
  const uint32_t scale = ra_pgm_word(&kScale[decimals]);
  float scale_f;
  ra_memcpy_pgm(&scale_f, &kScaleF[decimals], sizeof(scale_f));
  uint32_t whole = (uint32_t)a;
  uint32_t frac = (uint32_t)((a - (float)whole) * scale_f + 0.5f);
  if (frac >= scale) {
    ++whole;
    frac -= scale;
  }
  // One put for the number (each put is a ring write per port, interrupts held).
  uint8_t buf[22];
  uint8_t n = 0;
  if ((bits >> 31) && (whole || frac)) buf[n++] = '-';
  n = (uint8_t)(n + decimal(whole, 1, buf + n));
  if (decimals) {
    buf[n++] = '.';
    n = (uint8_t)(n + decimal(frac, decimals, buf + n));
  }
  put(buf, n);
  return *this;
}

}  // namespace proto
}  // namespace redarm
