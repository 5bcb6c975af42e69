// The two seams the core is driven through: the Mega's UART and the WebSocket clients.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace redarm {
namespace d1 {

// The Mega's UART (Serial on the D1). Never blocks: writable() is the room in its TX FIFO.
class UartPort {
 public:
  virtual size_t writable() = 0;
  virtual size_t write(const uint8_t* data, size_t n) = 0;  // at most writable() bytes

 protected:
  ~UartPort() = default;
};

// The WebSocket server. ids are the server's client ids (AsyncWebSocketClient::id()).
class WsTransport {
 public:
  // Queues one text frame; false when the client's queue is full (nothing queued).
  virtual bool send(uint32_t id, const char* text, size_t len) = 0;
  // Closes the connection with a WebSocket close code; the server reports the disconnect later.
  virtual void close(uint32_t id, uint16_t code) = 0;

 protected:
  ~WsTransport() = default;
};

}  // namespace d1
}  // namespace redarm
