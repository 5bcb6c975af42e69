// Bytes for the Mega's UART (see tx_queue.h).
#include "core/tx_queue.h"

namespace redarm {
namespace d1 {

bool TxQueue::push_line(const char* line, size_t len) {
  if (len + 1 > kTxQueueBytes - count_) return false;
  size_t tail = (head_ + count_) % kTxQueueBytes;
  for (size_t i = 0; i < len; i++) {
    ring_[tail] = (uint8_t)line[i];
    tail = (tail + 1) % kTxQueueBytes;
  }
  ring_[tail] = '\n';
  count_ += len + 1;
  return true;
}

void TxQueue::push_realtime(char byte) {
  if (byte == '!') {
    stop_pending_ = true;
    // Keep only the rest of a started line, up to and including its '\n'.
    size_t keep = 0;
    if (started_) {
      while (keep < count_ && ring_[(head_ + keep) % kTxQueueBytes] != '\n') keep++;
      if (keep < count_) keep++;
    }
    count_ = keep;
  } else if (byte == '?') {
    status_pending_ = true;
  }
}

void TxQueue::drain(UartPort& uart) {
  size_t room = uart.writable();
  if (room == 0) return;
  if (stop_pending_) {
    const uint8_t b = '!';
    if (uart.write(&b, 1) != 1) return;
    stop_pending_ = false;
    room--;
  }
  if (status_pending_ && room > 0) {
    const uint8_t b = '?';
    if (uart.write(&b, 1) != 1) return;
    status_pending_ = false;
    room--;
  }
  while (room > 0 && count_ > 0) {
    size_t run = kTxQueueBytes - head_;  // contiguous bytes before the ring wraps
    if (run > count_) run = count_;
    if (run > room) run = room;
    size_t n = uart.write(ring_ + head_, run);
    if (n == 0) return;
    // Track whether the byte at the new head starts a line (for '!' handling).
    started_ = ring_[(head_ + n - 1) % kTxQueueBytes] != '\n';
    head_ = (head_ + n) % kTxQueueBytes;
    count_ -= n;
    room -= n;
    if (n < run) return;
  }
  if (count_ == 0) started_ = false;
}

void TxQueue::clear() {
  head_ = 0;
  count_ = 0;
  started_ = false;
  stop_pending_ = false;
  status_pending_ = false;
}

}  // namespace d1
}  // namespace redarm
