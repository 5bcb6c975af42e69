// The motion queue: a ring of blocks (joint moves, lines, dwells) between parser and executor.
#pragma once

#include <stdint.h>

namespace redarm {
namespace motion {

enum class BlockKind : uint8_t { Joint = 0, Line, Dwell };

enum BlockFlag : uint8_t {
  kBlkHasPhi = 0x01,   // Line: phi interpolated to phi (R given); else phi held
  kBlkZ = 0x02,        // z_mm is a target
  kBlkGrip = 0x04,     // grip_pct is a target
  kBlkJoints = 0x08,   // Joint: the joints move
};

struct Block {
  BlockKind kind;
  uint8_t flags;
  uint8_t type;         // Line: the solution type held along the line
  uint8_t port;         // the port that sent it (runtime errors name it)
  float duration_ms;
  float a[4];           // Joint: target joints (rad); Line: x_mm, y_mm, phi_rad, unused
  float z_mm;
  float grip_pct;
};

// 48 blocks of 32 bytes: 1.5 KB, what the RAM budget allows next to the serial rings.
constexpr uint8_t kQueueSize = 48;

class Queue {
 public:
  Queue() : head_(0), tail_(0), count_(0) {}
  uint8_t count() const { return count_; }
  uint8_t free_slots() const { return (uint8_t)(kQueueSize - count_); }
  bool empty() const { return count_ == 0; }
  bool full() const { return count_ == kQueueSize; }
  bool push(const Block& b);
  // Building a block in place: the slot push() would fill (nullptr when full), then
  // commit_slot() queues what was written there. Nothing is queued without the commit.
  Block* next_slot() { return full() ? nullptr : &blocks_[head_]; }
  void commit_slot();
  const Block* front() const { return count_ ? &blocks_[tail_] : nullptr; }
  // The block after the front one (the executor prepares its start while the front runs).
  const Block* second() const {
    return count_ > 1 ? &blocks_[tail_ + 1 == kQueueSize ? 0 : tail_ + 1] : nullptr;
  }
  void pop();
  void clear() { head_ = tail_ = count_ = 0; }

 private:
  Block blocks_[kQueueSize];
  uint8_t head_, tail_, count_;
};

}  // namespace motion
}  // namespace redarm
