// Test doubles for the D1 core's seams: a WebSocket server with bounded queues, a UART.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "core/hub.h"

namespace d1test {

struct FakeWs : redarm::d1::WsTransport {
  std::map<uint32_t, std::vector<std::string>> frames;
  std::map<uint32_t, uint16_t> closed;
  std::map<uint32_t, size_t> cap;  // queue room per client (absent = unlimited)
  bool send(uint32_t id, const char* text, size_t len) override {
    auto c = cap.find(id);
    if (c != cap.end()) {
      if (c->second == 0) return false;
      c->second--;
    }
    frames[id].emplace_back(text, len);
    return true;
  }
  void close(uint32_t id, uint16_t code) override { closed[id] = code; }
  std::string last(uint32_t id) { return frames[id].empty() ? "" : frames[id].back(); }
  // Frames of client id that contain s.
  int count(uint32_t id, const std::string& s) {
    int n = 0;
    for (auto& f : frames[id]) n += f.find(s) != std::string::npos;
    return n;
  }
};

struct FakeUart : redarm::d1::UartPort {
  std::string out;
  size_t room = 1 << 20;
  size_t writable() override { return room; }
  size_t write(const uint8_t* d, size_t n) override {
    if (n > room) n = room;
    out.append((const char*)d, n);
    room -= n;
    return n;
  }
};

}  // namespace d1test
