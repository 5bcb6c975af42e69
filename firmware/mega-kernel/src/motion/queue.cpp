// Ring operations of the motion queue (loop context only: no ISR touches it).
#include "motion/queue.h"

namespace redarm {
namespace motion {

bool Queue::push(const Block& b) {
  if (full()) return false;
  blocks_[head_] = b;
  head_ = (uint8_t)((head_ + 1) % kQueueSize);
  ++count_;
  return true;
}

void Queue::pop() {
  if (!count_) return;
  tail_ = (uint8_t)((tail_ + 1) % kQueueSize);
  --count_;
}

}  // namespace motion
}  // namespace redarm
