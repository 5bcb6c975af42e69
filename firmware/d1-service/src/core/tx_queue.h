// Bytes for the Mega's UART: whole lines in a bounded ring, real-time bytes overtaking them.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "core/config.h"
#include "core/ports.h"

namespace redarm {
namespace d1 {

class TxQueue {
 public:
  // Queues line + '\n' whole, or nothing (false: no room). The line has no newline.
  bool push_line(const char* line, size_t len);
  // '!' or '?': written ahead of every queued line, even mid-line (the kernel picks real-time
  // bytes out before line assembly). '!' also drops the queued lines, except the rest of a
  // line already started (so no half line reaches the Mega).
  void push_realtime(char byte);
  // Writes as much as the UART has room for; never waits.
  void drain(UartPort& uart);
  size_t used() const { return count_; }
  size_t free_bytes() const { return kTxQueueBytes - count_; }
  bool mid_line() const { return started_; }
  void clear();

 private:
  uint8_t ring_[kTxQueueBytes];
  size_t head_ = 0;   // next byte to write to the UART
  size_t count_ = 0;
  bool started_ = false;  // the first byte of the line at head_ went out, its rest not yet
  bool stop_pending_ = false;
  bool status_pending_ = false;
};

}  // namespace d1
}  // namespace redarm
