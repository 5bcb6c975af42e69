// Browser frame classification (see frame_rules.h).
#include "core/frame_rules.h"

namespace redarm {
namespace d1 {

const char* reject_code(Reject r) {
  switch (r) {
    case Reject::kTooLong: return "too_long";
    case Reject::kBinary: return "binary";
    case Reject::kNotAscii: return "not_ascii";
    case Reject::kMultiLine: return "multi_line";
    case Reject::kNotController: return "not_controller";
    case Reject::kFlood: return "flood";
    case Reject::kQueueFull: return "queue_full";
    case Reject::kMegaAbsent: return "mega_absent";
    case Reject::kBadControl: return "bad_control";
    case Reject::kBadPin: return "bad_pin";
    case Reject::kNone: break;
  }
  return "none";
}

FrameCheck classify_frame(const char* f, size_t len, size_t line_max) {
  FrameCheck out{FrameKind::kIgnore, Reject::kNone, 0};
  if (len == 1 && f[0] == '!') { out.kind = FrameKind::kStop; return out; }
  if (len == 1 && f[0] == '?') { out.kind = FrameKind::kStatus; return out; }
  if (len > 0 && f[0] == '{') { out.kind = FrameKind::kControl; return out; }
  size_t n = len;
  if (n >= 2 && f[n - 2] == '\r' && f[n - 1] == '\n') n -= 2;
  else if (n >= 1 && f[n - 1] == '\n') n -= 1;
  bool blank = true;
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)f[i];
    if (c == '\r' || c == '\n') { out.kind = FrameKind::kRejected; out.reject = Reject::kMultiLine; return out; }
  }
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)f[i];
    if (c < 0x20 || c > 0x7E) { out.kind = FrameKind::kRejected; out.reject = Reject::kNotAscii; return out; }
    if (c != ' ') blank = false;
  }
  if (n > line_max - 1) { out.kind = FrameKind::kRejected; out.reject = Reject::kTooLong; return out; }
  if (blank) return out;  // empty or all blank: ignored without a reply
  out.kind = FrameKind::kLine;
  out.line_len = n;
  return out;
}

}  // namespace d1
}  // namespace redarm
