// Helpers shared by the HerkuleX suites: hex parsing and a model-backed fake bus link.
#pragma once

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <string>
#include <vector>

#include "../../sim/models/herkulex_model.h"

namespace hxtest {

inline std::vector<uint8_t> hex(const char* s) {
  std::vector<uint8_t> v;
  while (*s) {
    while (*s == ' ') ++s;
    if (!*s) break;
    char* end = nullptr;
    v.push_back((uint8_t)strtoul(std::string(s, 2).c_str(), &end, 16));
    s += 2;
  }
  return v;
}

inline std::string to_hex(const uint8_t* b, size_t n) {
  std::string s;
  char buf[4];
  for (size_t i = 0; i < n; ++i) {
    snprintf(buf, sizeof buf, i ? " %02X" : "%02X", b[i]);
    s += buf;
  }
  return s;
}
inline std::string to_hex(const std::vector<uint8_t>& v) { return to_hex(v.data(), v.size()); }

// Send a frame to the bus model byte by byte at the wire rate from t_s; returns the end time.
inline double send(hxmodel::BusModel& bus, const std::vector<uint8_t>& f, double t_s) {
  for (uint8_t b : f) {
    t_s += bus.byte_time_s();
    bus.on_mcu_byte(b, t_s);
  }
  return t_s;
}

// Collect every reply byte that completes by until_s.
inline std::vector<uint8_t> collect(hxmodel::BusModel& bus, double until_s) {
  std::vector<uint8_t> v;
  uint8_t b;
  bus.advance(until_s);
  while (bus.next_reply_byte(until_s, &b)) v.push_back(b);
  return v;
}

}  // namespace hxtest
