// Hub, Mega side: lines to and from the UART, seq, own-line replies, link state, timers.
#include <string.h>

#include "core/hub.h"
#include "core/json_lite.h"

namespace redarm {
namespace d1 {

const char* mega_state_name(MegaState s) {
  switch (s) {
    case MegaState::kUp: return "up";
    case MegaState::kNoisy: return "noisy";
    case MegaState::kSilent: break;
  }
  return "silent";
}

void Hub::set_wifi_up(bool up, uint32_t now_ms) {
  if (up != wifi_up_) link_due_ = true;
  wifi_up_ = up;
}

void Hub::note_write(uint32_t now_ms) {
  if (!unanswered_) {
    unanswered_ = true;
    unanswered_since_ms_ = now_ms;
  }
}

void Hub::echo_tx(uint32_t client, const char* line, size_t len) {
  JsonOut j(out_, sizeof out_);
  size_t n = j.str("type", "tx").num("client", client).str("line", line, len).finish();
  broadcast(out_, n);
}

void Hub::to_mega_realtime(Slot& s, char byte, uint32_t now_ms) {
  tx_.push_realtime(byte);
  if (byte == '!') {
    // The kernel clears its queue on '!': lines it had will get no reply, nor will the lines
    // we just dropped, so forget who was waiting.
    await_len_ = 0;
  }
  note_write(now_ms);
  tx_.drain(uart_);  // at once, ahead of everything held
  uint32_t id = s.id;
  s.rejects_in_row = 0;
  echo_tx(id, &byte, 1);
}

void Hub::to_mega_line(Slot& s, const char* line, size_t len, uint32_t now_ms) {
  if (controller_ != s.id) {
    reject(s, Reject::kNotController,
           controller_ ? "another client has control; send take first" : "control is free; send take first",
           line, len);
    return;
  }
  if (!tx_.push_line(line, len)) {
    reject(s, Reject::kQueueFull, "the D1's buffer toward the Mega is full; send again after the next reply",
           line, len);
    return;
  }
  awaits(false);
  note_write(now_ms);
  stats_.lines_to_mega++;
  s.rejects_in_row = 0;
  uint32_t id = s.id;
  tx_.drain(uart_);
  echo_tx(id, line, len);
}

void Hub::awaits(bool own) {
  if (await_len_ > kAwaitMax) await_len_ = 0;  // a Mega that stopped answering: forget
  await_own_[(await_head_ + await_len_) % (kAwaitMax + 1)] = own;
  await_len_++;
}

bool Hub::pop_await_own() {
  bool own = await_own_[await_head_];
  await_head_ = (uint8_t)((await_head_ + 1) % (kAwaitMax + 1));
  await_len_--;
  return own;
}

void Hub::send_link_line(uint32_t now_ms) {
  char line[24];
  uint8_t s = !wifi_up_ ? 0 : (count_ ? 2 : 1);
  size_t n = 0;
  const char* head = "M2700 S";
  memcpy(line, head, 7);
  n = 7;
  line[n++] = (char)('0' + s);
  line[n++] = ' ';
  line[n++] = 'C';
  line[n++] = (char)('0' + count_);  // count_ <= kMaxClients < 10
  if (tx_.push_line(line, n)) {
    awaits(true);
    note_write(now_ms);
    link_due_ = false;
    last_link_ms_ = now_ms;
  }
}

void Hub::set_mega(MegaState st) {
  if (st == mega_) return;
  mega_ = st;
  JsonOut j(out_, sizeof out_);
  const char* text = st == MegaState::kUp ? "lines arrive"
                     : st == MegaState::kNoisy ? "non-text bytes from the Mega: wrong baud rate, a reset or a loose wire"
                                               : "no reply from the Mega for 3 s: is it powered and wired to TX2/RX2?";
  size_t n = j.str("type", "mega").str("state", mega_state_name(st)).str("text", text).finish();
  broadcast(out_, n);
}

static bool starts(const uint8_t* l, size_t n, const char* p) {
  size_t k = strlen(p);
  return n >= k && memcmp(l, p, k) == 0;
}

void Hub::mega_line(const uint8_t* l, size_t len, bool cut, uint32_t now_ms) {
  if (mega_ != MegaState::kNoisy) set_mega(MegaState::kUp);
  if (starts(l, len, "@boot")) {
    await_len_ = 0;  // a reset forgets every line in flight
  } else if (!cut && ((len == 2 && starts(l, len, "ok")) || starts(l, len, "ok ") || starts(l, len, "error:")) &&
             await_len_ > 0) {
    if (pop_await_own()) {
      stats_.swallowed++;
      return;
    }
  }
  seq_++;
  stats_.lines_from_mega++;
  // "<seq> <escaped line>"
  char* o = out_;
  char digits[11];
  size_t dn = 0;
  uint32_t v = seq_;
  do { digits[dn++] = (char)('0' + v % 10); v /= 10; } while (v);
  size_t n = 0;
  while (dn) o[n++] = digits[--dn];
  o[n++] = ' ';
  size_t text_at = n;
  for (size_t i = 0; i < len; i++) n += escape_byte(l[i], o + n);
  if (starts(l, len, "@status")) {
    memcpy(last_status_, o + text_at, n - text_at);
    last_status_[n - text_at] = 0;
    status_seen_ = true;
    last_status_ms_ = now_ms;
  }
  for (Slot& s : slots_)
    if (s.used) send_line(s, out_, n, now_ms);
  if (cut) {
    static const char kCut[] =
        "{\"type\":\"warn\",\"code\":\"mega_line_cut\",\"text\":\"a Mega line over 256 bytes was cut\"}";
    broadcast(kCut, sizeof kCut - 1);
  }
}

void Hub::on_mega_bytes(const uint8_t* data, size_t n, uint32_t now_ms) {
  now_ms_ = now_ms;
  if (n == 0) return;
  last_rx_ms_ = now_ms;
  unanswered_ = false;
  if (!noise_window_started_) {
    noise_window_started_ = true;
    noise_window_ms_ = now_ms;
  }
  for (size_t i = 0; i < n; i++) {
    MegaLineAssembler::Event e = asm_.feed(data[i]);
    if (e != MegaLineAssembler::kNone) mega_line(asm_.line(), asm_.length(), e == MegaLineAssembler::kCut, now_ms);
  }
  if (asm_.noise() > kNoisyBytesPerS) set_mega(MegaState::kNoisy);
}

void Hub::tick(uint32_t now_ms) {
  now_ms_ = now_ms;
  // Mega link: a one-second noise window; silence after being asked.
  if (noise_window_started_ && now_ms - noise_window_ms_ >= 1000) {
    bool noisy = asm_.noise() > kNoisyBytesPerS;
    asm_.clear_noise();
    noise_window_ms_ = now_ms;
    if (!noisy && mega_ == MegaState::kNoisy) set_mega(MegaState::kUp);
  }
  if (unanswered_ && now_ms - unanswered_since_ms_ >= kSilentMs) set_mega(MegaState::kSilent);

  // Clients: timeouts, stalls, pings.
  bool ping_due = !ping_started_ || now_ms - last_ping_ms_ >= kPingMs;
  if (!ping_started_) { ping_started_ = true; last_ping_ms_ = now_ms; ping_due = false; }
  if (ping_due) { last_ping_ms_ = now_ms; ping_id_++; }
  for (Slot& s : slots_) {
    if (!s.used) continue;
    // A drained queue ends the stall clock: backlog out, then the dropped count.
    if (s.full && flush_backlog(s) && send_dropped_warn(s)) s.full = false;
    if (now_ms - s.last_rx_ms >= kTimeoutMs) {
      evict(s, 4000, "timeout", "nothing received for 15000 ms");
    } else if (s.full && now_ms - s.full_since_ms >= kStallMs) {
      evict(s, 4001, "stalled", "send queue full for 2 s");
    } else if (ping_due) {
      JsonOut j(out_, sizeof out_);
      size_t n = j.str("type", "ping").num("id", ping_id_).finish();
      send_control(s, out_, n);
    }
  }

  // Own lines and polls toward the Mega. The first: a bare line end, which closes the boot
  // log's noise as a line of its own (its error:4, or ok when there was none, is swallowed).
  if (!line_closed_ && tx_.push_line("", 0)) {
    awaits(true);
    note_write(now_ms);
    line_closed_ = true;
  }
  if (link_due_ || now_ms - last_link_ms_ >= kLinkLineMs) send_link_line(now_ms);
  if (count_ > 0 && now_ms - last_poll_ms_ >= kStatusMs &&
      (!status_seen_ || now_ms - last_status_ms_ >= kStatusMs)) {
    tx_.push_realtime('?');
    note_write(now_ms);
    last_poll_ms_ = now_ms;
  }
  tx_.drain(uart_);
}

}  // namespace d1
}  // namespace redarm
