// Mega UART bytes to complete lines (see line_assembler.h).
#include "core/line_assembler.h"

#include <string.h>

namespace redarm {
namespace d1 {

size_t escape_byte(uint8_t b, char* out) {
  static const char kHex[] = "0123456789ABCDEF";
  if (b == '\\') {
    out[0] = '\\';
    out[1] = '\\';
    return 2;
  }
  if (b >= 0x20 && b <= 0x7E) {
    out[0] = (char)b;
    return 1;
  }
  out[0] = '\\';
  out[1] = 'x';
  out[2] = kHex[b >> 4];
  out[3] = kHex[b & 15];
  return 4;
}

MegaLineAssembler::Event MegaLineAssembler::feed(uint8_t b) {
  if (b == '\n') {
    bool was_discarding = discarding_;
    size_t n = len_;
    if (n > 0 && buf_[n - 1] == '\r') n--;
    len_ = 0;
    discarding_ = false;
    if (was_discarding) return kNone;  // the cut part was already delivered
    memcpy(out_, buf_, n);
    out_len_ = n;
    return kLine;
  }
  if (!((b >= 0x20 && b <= 0x7E) || b == '\r' || b == '\t')) noise_++;
  if (discarding_) return kNone;
  buf_[len_++] = b;
  if (len_ >= kMegaLineCut) {
    memcpy(out_, buf_, len_);
    out_len_ = len_;
    len_ = 0;
    discarding_ = true;
    return kCut;
  }
  return kNone;
}

}  // namespace d1
}  // namespace redarm
