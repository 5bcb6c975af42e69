// The whole kernel (app::step on the native board) with the herkulex area's servo models on
// its bus UART, in simulated time: lines in, replies out, servo angles checked.
#pragma once

#include <gtest/gtest.h>
#include <math.h>

#include <deque>
#include <string>
#include <utility>

#include "../../sim/models/herkulex_model.h"
#include "app/kernel.h"
#include "board/native/fake_board.h"
#include "protocol/gcode.h"

namespace ktest {

using redarm::board::kPortBus;
using redarm::board::kPortUsb;
using redarm::board::kPortWifi;

class KernelSim {
 public:
  explicit KernelSim(bool fresh_eeprom = true) : model({1, 2, 3, 4}) {
    if (fresh_eeprom) redarm::fake::reset_all();
    redarm::app::begin();
    run_ms(300);  // the bus init sequence
  }

  void tick(uint32_t us) {
    int16_t b;
    while ((b = redarm::fake::tx_pop(kPortBus)) >= 0) {
      wire_s = (wire_s > t_s ? wire_s : t_s) + model.byte_time_s();
      out.push_back(std::make_pair(wire_s, (uint8_t)b));
      ++bus_bytes;
    }
    redarm::fake::advance_us(us);
    t_s += us / 1e6;
    while (!out.empty() && out.front().first <= t_s) {
      model.on_mcu_byte(out.front().second, out.front().first);
      out.pop_front();
    }
    model.advance(t_s);
    uint8_t r;
    while (model.next_reply_byte(t_s, &r)) redarm::fake::inject(kPortBus, (const char*)&r, 1);
    redarm::app::step();
  }

  void run_ms(double ms) {
    for (int i = 0; i < (int)(ms * 10); ++i) tick(100);
  }

  // Everything the port received since the last take.
  std::string take(redarm::board::Port p) {
    std::string s = redarm::fake::tx(p);
    redarm::fake::tx_clear(p);
    return s;
  }

  // Sends a line and runs until its final reply (ok / error:) arrives; returns the output.
  std::string send(const std::string& line, redarm::board::Port p = kPortUsb,
                   double timeout_ms = 5000) {
    redarm::fake::inject(p, (line + "\n").c_str());
    std::string got;
    for (int i = 0; i < timeout_ms * 10; ++i) {
      tick(100);
      got += take(p);
      if (final_reply(got)) break;
    }
    return got;
  }

  static bool final_reply(const std::string& text) {
    size_t start = 0;
    while (start < text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) return false;
      std::string line = text.substr(start, end - start);
      if (line.compare(0, 2, "ok") == 0 || line.compare(0, 6, "error:") == 0) return true;
      start = end + 1;
    }
    return false;
  }

  // The final reply line of an output.
  static std::string reply(const std::string& text) {
    size_t start = 0;
    std::string last;
    while (start < text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) break;
      std::string line = text.substr(start, end - start);
      if (line.compare(0, 2, "ok") == 0 || line.compare(0, 6, "error:") == 0) last = line;
      start = end + 1;
    }
    return last;
  }

  float servo_deg(int id) { return model.position_deg(id); }

  static std::string numbered(uint32_t n, const std::string& cmd) {
    std::string body = "N" + std::to_string(n) + " " + cmd;
    uint8_t cs = redarm::proto::xor_checksum(body.c_str(), body.c_str() + body.size());
    return body + "*" + std::to_string(cs);
  }

  hxmodel::BusModel model;
  double t_s = 0, wire_s = 0;
  uint32_t bus_bytes = 0;
  std::deque<std::pair<double, uint8_t>> out;
};

}  // namespace ktest
