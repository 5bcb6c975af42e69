// Mega UART bytes to complete, escaped lines: bounded, so babble or binary noise never overflows.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "core/config.h"

namespace redarm {
namespace d1 {

// Appends the docs/websocket.md 2 escape of one byte (printable as is, '\\' doubled, else \xNN)
// to out; returns the number of chars written (1, 2 or 4).
size_t escape_byte(uint8_t b, char* out);

class MegaLineAssembler {
 public:
  enum Event : uint8_t { kNone, kLine, kCut };
  // Feeds one byte. kLine: line()/length() hold a complete line (CR before LF removed),
  // kCut: the same, but the line reached kMegaLineCut and the rest up to '\n' is dropped.
  Event feed(uint8_t b);
  const uint8_t* line() const { return out_; }
  size_t length() const { return out_len_; }
  // Bytes seen that are not printable text (for the link's `noisy` state); caller resets it.
  uint32_t noise() const { return noise_; }
  void clear_noise() { noise_ = 0; }
  void reset() { len_ = 0; discarding_ = false; }

 private:
  uint8_t buf_[kMegaLineCut];
  uint8_t out_[kMegaLineCut];
  size_t len_ = 0;
  size_t out_len_ = 0;
  bool discarding_ = false;
  uint32_t noise_ = 0;
};

}  // namespace d1
}  // namespace redarm
