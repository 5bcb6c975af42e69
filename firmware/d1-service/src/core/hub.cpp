// Hub, client side: membership, control, take-over, flood limits, eviction (see hub.h).
#include <string.h>

#include "core/hub.h"
#include "core/json_lite.h"

namespace redarm {
namespace d1 {

void Hub::set_pin(const char* pin) {
  strncpy(pin_, pin ? pin : "", sizeof pin_ - 1);
  pin_[sizeof pin_ - 1] = 0;
}

Hub::Slot* Hub::find(uint32_t id) {
  for (Slot& s : slots_)
    if (s.used && s.id == id) return &s;
  return nullptr;
}

void Hub::mark_full(Slot& s) {
  if (!s.full) {
    s.full = true;
    s.full_since_ms = now_ms_;
  }
}

bool Hub::flush_backlog(Slot& s) {
  while (s.bl_count) {
    if (!ws_.send(s.id, s.backlog[s.bl_head], s.bl_len[s.bl_head])) return false;
    s.bl_head = (uint8_t)((s.bl_head + 1) % kBacklogFrames);
    s.bl_count--;
  }
  return true;
}

bool Hub::send_control(Slot& s, const char* frame, size_t len) {
  if (s.bl_count == 0 && ws_.send(s.id, frame, len)) return true;
  // Control messages are never dropped: they wait in the backlog, in order; a client whose
  // backlog is full too is stalled.
  if (len > kBacklogBytes || s.bl_count == kBacklogFrames) {
    if (s.used) evict(s, 4001, nullptr, "send queue full");
    return false;
  }
  uint8_t at = (uint8_t)((s.bl_head + s.bl_count) % kBacklogFrames);
  memcpy(s.backlog[at], frame, len);
  s.bl_len[at] = (uint16_t)len;
  s.bl_count++;
  mark_full(s);
  return true;
}

bool Hub::send_dropped_warn(Slot& s) {
  if (s.dropped) {
    char warn[128];
    char text[64];
    size_t tn = 0;
    uint32_t n = s.dropped;
    JsonOut w(warn, sizeof warn);
    // "<n> Mega lines dropped: this client read too slowly"
    char digits[11];
    size_t dn = 0;
    do { digits[dn++] = (char)('0' + n % 10); n /= 10; } while (n);
    while (dn) text[tn++] = digits[--dn];
    const char* rest = " Mega lines dropped: this client read too slowly";
    memcpy(text + tn, rest, strlen(rest));
    tn += strlen(rest);
    w.str("type", "warn").str("code", "dropped").num("count", s.dropped).str("text", text, tn);
    size_t wl = w.finish();
    if (!ws_.send(s.id, warn, wl)) return false;
    s.dropped = 0;
  }
  return true;
}

void Hub::send_line(Slot& s, const char* frame, size_t len, uint32_t now_ms) {
  if (!flush_backlog(s)) {
    s.dropped++;
    stats_.dropped++;
    return;
  }
  if (!send_dropped_warn(s)) {
    s.dropped++;
    stats_.dropped++;
    return;
  }
  if (ws_.send(s.id, frame, len)) {
    s.full = false;
    return;
  }
  s.dropped++;
  stats_.dropped++;
  mark_full(s);
}

void Hub::broadcast(const char* frame, size_t len) {
  for (Slot& s : slots_)
    if (s.used) send_control(s, frame, len);
}

void Hub::announce_roles() {
  for (Slot& s : slots_) {
    if (!s.used) continue;
    char buf[96];  // not out_: an eviction inside a broadcast must not overwrite its frame
    JsonOut j(buf, sizeof buf);
    j.str("type", "role").str("role", controller_ == s.id ? "control" : "observe");
    if (controller_) j.num("controller", controller_); else j.null("controller");
    size_t n = j.num("clients", count_).finish();
    send_control(s, buf, n);
  }
}

void Hub::send_hello(Slot& s) {
  JsonOut j(out_, sizeof out_);
  j.str("type", "hello").str("proto", "redarm-ws").num("version", 1).str("bridge", "d1")
      .num("client", s.id).str("role", controller_ == s.id ? "control" : "observe");
  if (controller_) j.num("controller", controller_); else j.null("controller");
  j.num("clients", count_).num("max_clients", kMaxClients).num("line_max", kLineMax)
      .num("seq", seq_).str("mega", mega_state_name(mega_));
  j.str("mega_text", mega_ == MegaState::kUp ? "lines arrive"
                     : mega_ == MegaState::kNoisy ? "non-text bytes from the Mega: wrong baud rate, a reset or a loose wire"
                                                  : "no line from the Mega yet, or none for 3 s");
  j.num("ping_ms", kPingMs).num("timeout_ms", kTimeoutMs).num("status_ms", kStatusMs)
      .boolean("pin", pin_[0] != 0);
  JsonOut rest = j;  // the part before status, to retry without it
  if (status_seen_) j.str("status", last_status_); else j.null("status");
  size_t n = j.finish();
  if (n == 0) n = rest.null("status").finish();  // a status that does not fit is left out
  send_control(s, out_, n);
}

bool Hub::on_connect(uint32_t id, uint32_t now_ms) {
  now_ms_ = now_ms;
  if (find(id)) return true;  // already known (a repeated event): nothing to do
  Slot* free_slot = nullptr;
  for (Slot& s : slots_)
    if (!s.used) { free_slot = &s; break; }
  if (!free_slot) {
    static const char kBye[] =
        "{\"type\":\"bye\",\"code\":\"full\",\"text\":\"client cap reached; try again later\"}";
    ws_.send(id, kBye, sizeof kBye - 1);
    ws_.close(id, 1013);
    stats_.refused_full++;
    return false;
  }
  Slot& s = *free_slot;
  s = Slot();
  s.used = true;
  s.id = id;
  s.last_rx_ms = now_ms;
  s.tokens_milli = kBucketFrames * 1000u;
  s.tokens_ms = now_ms;
  count_++;
  if (controller_ == 0 && pin_[0] == 0) controller_ = id;
  link_due_ = true;  // M2700 at once: the count changed
  send_hello(s);
  if (s.used) announce_roles();
  return true;
}

void Hub::on_disconnect(uint32_t id, uint32_t now_ms) {
  now_ms_ = now_ms;
  Slot* s = find(id);
  if (!s) return;  // refused or already evicted
  s->used = false;
  count_--;
  if (controller_ == id) controller_ = 0;
  link_due_ = true;
  announce_roles();
}

void Hub::evict(Slot& s, uint16_t close_code, const char* bye, const char* text) {
  if (bye) {
    char buf[128];  // not out_ (see announce_roles)
    JsonOut j(buf, sizeof buf);
    size_t n = j.str("type", "bye").str("code", bye).str("text", text).finish();
    ws_.send(s.id, buf, n);
  }
  uint32_t id = s.id;
  s.used = false;  // the slot is free now; the later disconnect event finds nothing
  count_--;
  stats_.evicted++;
  if (controller_ == id) controller_ = 0;
  link_due_ = true;
  ws_.close(id, close_code);
  announce_roles();
}

bool Hub::take_token(Slot& s, uint32_t now_ms) {
  uint32_t add = (now_ms - s.tokens_ms) * kRefillPerS;  // milli-frames
  s.tokens_ms = now_ms;
  uint32_t cap = kBucketFrames * 1000u;
  s.tokens_milli = (cap - s.tokens_milli < add) ? cap : s.tokens_milli + add;
  if (s.tokens_milli < 1000) return false;
  s.tokens_milli -= 1000;
  return true;
}

void Hub::reject(Slot& s, Reject r, const char* text, const char* frame, size_t len) {
  stats_.rejected++;
  s.rejects_in_row++;
  JsonOut j(out_, sizeof out_);
  j.str("type", "error").str("code", reject_code(r)).str("text", text);
  if (frame) j.str("line", frame, len > 64 ? 64 : len);
  size_t n = j.finish();
  if (!send_control(s, out_, n)) return;
  if (s.rejects_in_row > kRejectsToClose) evict(s, 4002, "flood", "too many rejected frames in a row");
}

void Hub::on_binary(uint32_t id, uint32_t now_ms) {
  now_ms_ = now_ms;
  Slot* s = find(id);
  if (!s) return;
  s->last_rx_ms = now_ms;
  reject(*s, Reject::kBinary, "binary frames are not accepted; send text lines", nullptr, 0);
}

void Hub::on_partial(uint32_t id, bool binary, const char* first, size_t first_len,
                     uint64_t total_len, uint32_t now_ms) {
  now_ms_ = now_ms;
  Slot* s = find(id);
  if (!s) return;
  s->last_rx_ms = now_ms;
  if (total_len > kFrameHardMax) {
    evict(*s, 1009, nullptr, "frame too big");
    return;
  }
  if (binary) reject(*s, Reject::kBinary, "binary frames are not accepted; send text lines", nullptr, 0);
  else reject(*s, Reject::kTooLong, "frame too long for one line", first, first_len);
}

void Hub::on_text(uint32_t id, const char* f, size_t len, uint32_t now_ms) {
  now_ms_ = now_ms;
  Slot* sp = find(id);
  if (!sp) return;
  Slot& s = *sp;
  s.last_rx_ms = now_ms;
  if (len > kFrameHardMax) {
    evict(s, 1009, nullptr, "frame too big");
    return;
  }
  FrameCheck fc = classify_frame(f, len, kLineMax);
  if (fc.kind == FrameKind::kStop) {  // from anyone, never rate-limited
    to_mega_realtime(s, '!', now_ms);
    return;
  }
  if (!take_token(s, now_ms)) {
    reject(s, Reject::kFlood, "too many frames: at most 20 per second", f, len);
    return;
  }
  switch (fc.kind) {
    case FrameKind::kStatus: to_mega_realtime(s, '?', now_ms); break;
    case FrameKind::kControl: on_control(s, f, len, now_ms); break;
    case FrameKind::kLine: to_mega_line(s, f, fc.line_len, now_ms); break;
    case FrameKind::kRejected: {
      const char* text = fc.reject == Reject::kMultiLine ? "one line per frame: a CR or LF inside the frame"
                         : fc.reject == Reject::kNotAscii ? "a character outside printable ASCII"
                                                          : "line too long; the Mega takes at most 95 characters";
      reject(s, fc.reject, text, f, len);
      break;
    }
    default: break;  // blank: ignored
  }
}

void Hub::on_control(Slot& s, const char* f, size_t len, uint32_t now_ms) {
  if (!json_is_object(f, len)) {
    reject(s, Reject::kBadControl, "control message is not a valid JSON object", f, len);
    return;
  }
  char type[12];
  if (!json_string(json_get(f, len, "type"), type, sizeof type)) {
    reject(s, Reject::kBadControl, "control message must have a known string 'type'", f, len);
    return;
  }
  if (strcmp(type, "ping") == 0) {
    JsonValue id = json_get(f, len, "id");
    JsonOut j(out_, sizeof out_);
    j.str("type", "pong");
    if (id.kind == JsonValue::kString || id.kind == JsonValue::kNumber) j.raw("id", id.raw, id.raw_len);
    else j.null("id");
    size_t n = j.finish();
    if (n == 0) n = JsonOut(out_, sizeof out_).str("type", "pong").null("id").finish();
    send_control(s, out_, n);
  } else if (strcmp(type, "pong") == 0) {
  } else if (strcmp(type, "hello") == 0) {
    JsonValue name = json_get(f, len, "name");
    if (!json_string(name, s.name, sizeof s.name)) s.name[sizeof s.name - 1] = 0;
  } else if (strcmp(type, "take") == 0) {
    if (pin_[0]) {
      if (s.pin_tried && now_ms - s.pin_try_ms < kPinTryMs) {
        reject(s, Reject::kBadPin, "one PIN attempt per second", f, len);
        return;
      }
      s.pin_tried = true;
      s.pin_try_ms = now_ms;
      char pin[sizeof pin_ + 1];
      if (!json_string(json_get(f, len, "pin"), pin, sizeof pin) || strcmp(pin, pin_) != 0) {
        reject(s, Reject::kBadPin, "wrong or missing PIN", f, len);
        return;
      }
    }
    if (controller_ != s.id) {
      controller_ = s.id;
      announce_roles();
    }
  } else if (strcmp(type, "release") == 0) {
    if (controller_ == s.id) {
      controller_ = 0;
      announce_roles();
    }
  } else {
    reject(s, Reject::kBadControl, "unknown control type", f, len);
    return;
  }
  if (s.used) s.rejects_in_row = 0;
}

}  // namespace d1
}  // namespace redarm
