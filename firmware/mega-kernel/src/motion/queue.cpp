// Ring operations of the motion queue (loop context only: no ISR touches it).
#include "motion/queue.h"

namespace redarm {
namespace motion {

bool Queue::push(const Block& b) {
  if (full()) return false;
  blocks_[head_] = b;
  head_ = head_ + 1 == kQueueSize ? 0 : (uint8_t)(head_ + 1);  // no division (~13 us on the AVR)
  ++count_;
  return true;
}

void Queue::commit_slot() {
  if (full()) return;
  head_ = head_ + 1 == kQueueSize ? 0 : (uint8_t)(head_ + 1);
  ++count_;
}

void Queue::pop() {
  if (!count_) return;
  tail_ = tail_ + 1 == kQueueSize ? 0 : (uint8_t)(tail_ + 1);
  --count_;
}

}  // namespace motion
}  // namespace redarm
