// The driver's ByteLink wired to the servo model in native simulated time: MCU bytes leave at
// the wire rate, reply bytes arrive when the model says they are complete.
#pragma once

#include <stdint.h>

#include <deque>
#include <functional>
#include <utility>
#include <vector>

#include "../../sim/models/herkulex_model.h"
#include "herkulex/hx_bus.h"

namespace hxtest {

class SimLink : public redarm::herkulex::ByteLink {
 public:
  explicit SimLink(hxmodel::BusModel& m) : model_(m) {}

  void write(const uint8_t* b, uint8_t n) override {
    for (uint8_t i = 0; i < n; ++i) {
      line_free_s_ = (line_free_s_ > now_s_ ? line_free_s_ : now_s_) + model_.byte_time_s();
      tx_.push_back(std::make_pair(line_free_s_, b[i]));
    }
  }
  bool read(uint8_t* b) override {
    if (rx_.empty()) return false;
    *b = rx_.front();
    rx_.pop_front();
    return true;
  }

  // Move the wire to t_s: deliver MCU bytes to the model, collect its replies.
  void step(double t_s) {
    now_s_ = t_s;
    while (!tx_.empty() && tx_.front().first <= t_s) {
      const uint8_t b = tx_.front().second;
      model_.on_mcu_byte(b, tx_.front().first);
      tx_.pop_front();
      frame_byte(b);
    }
    model_.advance(t_s);
    uint8_t b;
    while (model_.next_reply_byte(t_s, &b)) {
      if (drop_replies_ > 0) continue;
      rx_.push_back(b);
    }
  }
  void inject_raw(const std::vector<uint8_t>& bytes) { write(bytes.data(), (uint8_t)bytes.size()); }
  void inject_rx(const std::vector<uint8_t>& bytes) {
    rx_.insert(rx_.end(), bytes.begin(), bytes.end());
  }

  // Every complete frame the MCU sent, in order (for assertions and hooks).
  std::vector<std::vector<uint8_t>> frames;
  std::function<void(const std::vector<uint8_t>&)> on_frame;
  int drop_replies_ = 0;  // while > 0, reply bytes are lost on the wire

 private:
  void frame_byte(uint8_t b) {
    cur_.push_back(b);
    if (cur_.size() == 1 && b != 0xFF) cur_.clear();
    else if (cur_.size() == 2 && b != 0xFF) cur_.clear();
    else if (cur_.size() >= 3 && cur_.size() == cur_[2]) {
      frames.push_back(cur_);
      if (on_frame) on_frame(cur_);
      cur_.clear();
    }
  }
  hxmodel::BusModel& model_;
  double now_s_ = 0, line_free_s_ = 0;
  std::deque<std::pair<double, uint8_t>> tx_;
  std::deque<uint8_t> rx_;
  std::vector<uint8_t> cur_;
};

}  // namespace hxtest
