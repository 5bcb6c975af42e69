// Which browser text frames may become a Mega line (docs/websocket.md 2, "Rules for a line frame").
#pragma once
#include <stddef.h>

namespace redarm {
namespace d1 {

enum class FrameKind : unsigned char { kIgnore, kStop, kStatus, kControl, kLine, kRejected };

// The error codes of docs/websocket.md 3.3, as sent in `error.code`.
enum class Reject : unsigned char {
  kNone, kTooLong, kBinary, kNotAscii, kMultiLine, kNotController, kFlood, kQueueFull,
  kMegaAbsent, kBadControl, kBadPin
};
const char* reject_code(Reject r);

struct FrameCheck {
  FrameKind kind;
  Reject reject;     // when kind == kRejected
  size_t line_len;   // for kLine: the line's length after stripping one trailing CRLF/LF
};

// Classifies a text frame; line_max counts the newline (docs/protocol.json).
FrameCheck classify_frame(const char* frame, size_t len, size_t line_max);

}  // namespace d1
}  // namespace redarm
