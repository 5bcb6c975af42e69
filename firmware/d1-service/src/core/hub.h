// The D1's WebSocket hub: client policy, routing between clients and the Mega, liveness timers.
// Driven by explicit calls with now_ms (from the glue's loop and event callbacks), so the native
// tests can play whole scenarios. Fixed slots, no allocation.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "core/config.h"
#include "core/frame_rules.h"
#include "core/line_assembler.h"
#include "core/ports.h"
#include "core/tx_queue.h"

namespace redarm {
namespace d1 {

enum class MegaState : uint8_t { kUp, kSilent, kNoisy };
const char* mega_state_name(MegaState s);

struct HubStats {
  uint32_t lines_to_mega = 0;     // client lines accepted
  uint32_t lines_from_mega = 0;   // Mega lines pushed (got a seq)
  uint32_t swallowed = 0;         // replies to the D1's own lines
  uint32_t rejected = 0;          // error messages sent
  uint32_t dropped = 0;           // Mega lines dropped for slow clients
  uint32_t evicted = 0;
  uint32_t refused_full = 0;
};

class Hub {
 public:
  Hub(WsTransport& ws, UartPort& uart) : ws_(ws), uart_(uart) {}

  // Settings: an empty pin means "take" needs none and the first client gets control.
  void set_pin(const char* pin);
  // The Wi-Fi part of M2700's S: false = Wi-Fi down (S0), true = up (S1, S2 with clients).
  void set_wifi_up(bool up, uint32_t now_ms);

  // WebSocket events. on_connect returns false when the cap is hit: the client got `bye full`
  // and a close 1013, and holds no slot.
  bool on_connect(uint32_t id, uint32_t now_ms);
  void on_disconnect(uint32_t id, uint32_t now_ms);
  void on_text(uint32_t id, const char* data, size_t len, uint32_t now_ms);
  void on_binary(uint32_t id, uint32_t now_ms);
  // A message that arrives in pieces (fragmented or bigger than one TCP segment): the first
  // piece, and the whole message's length. Lines are short, so this is always rejected.
  void on_partial(uint32_t id, bool binary, const char* first, size_t first_len,
                  uint64_t total_len, uint32_t now_ms);

  // Bytes from the Mega's UART.
  void on_mega_bytes(const uint8_t* data, size_t n, uint32_t now_ms);
  // Timers and the UART drain: call every loop().
  void tick(uint32_t now_ms);

  uint8_t clients() const { return count_; }
  uint32_t controller() const { return controller_; }  // 0 = control free
  uint32_t seq() const { return seq_; }
  MegaState mega_state() const { return mega_; }
  const HubStats& stats() const { return stats_; }
  const TxQueue& tx() const { return tx_; }
  uint8_t awaiting() const { return await_len_; }

 private:
  struct Slot {
    bool used = false;
    uint32_t id = 0;
    char name[25] = {0};
    uint32_t last_rx_ms = 0;
    uint32_t tokens_milli = 0;
    uint32_t tokens_ms = 0;
    uint16_t rejects_in_row = 0;
    bool pin_tried = false;
    uint32_t pin_try_ms = 0;
    uint32_t dropped = 0;
    bool full = false;
    uint32_t full_since_ms = 0;
    uint8_t bl_head = 0;
    uint8_t bl_count = 0;
    uint16_t bl_len[kBacklogFrames] = {0};
    char backlog[kBacklogFrames][kBacklogBytes];
  };

  Slot* find(uint32_t id);
  void mark_full(Slot& s);
  bool flush_backlog(Slot& s);  // true when the backlog is empty
  bool send_dropped_warn(Slot& s);  // true when nothing (more) needs saying
  bool send_control(Slot& s, const char* frame, size_t len);
  void send_line(Slot& s, const char* frame, size_t len, uint32_t now_ms);
  void broadcast(const char* frame, size_t len);
  void announce_roles();
  void send_hello(Slot& s);
  void reject(Slot& s, Reject r, const char* text, const char* frame, size_t len);
  void evict(Slot& s, uint16_t close_code, const char* bye, const char* text);
  bool take_token(Slot& s, uint32_t now_ms);
  void on_control(Slot& s, const char* frame, size_t len, uint32_t now_ms);
  void to_mega_realtime(Slot& s, char byte, uint32_t now_ms);
  void to_mega_line(Slot& s, const char* line, size_t len, uint32_t now_ms);
  void echo_tx(uint32_t client, const char* line, size_t len);
  void awaits(bool own);
  bool pop_await_own();
  void send_link_line(uint32_t now_ms);
  void mega_line(const uint8_t* line, size_t len, bool cut, uint32_t now_ms);
  void set_mega(MegaState s);
  void note_write(uint32_t now_ms);

  WsTransport& ws_;
  UartPort& uart_;
  Slot slots_[kMaxClients];
  uint8_t count_ = 0;
  uint32_t controller_ = 0;
  uint32_t seq_ = 0;
  char pin_[17] = {0};
  bool wifi_up_ = false;

  TxQueue tx_;
  MegaLineAssembler asm_;
  bool await_own_[kAwaitMax + 1];
  uint8_t await_head_ = 0;
  uint8_t await_len_ = 0;

  MegaState mega_ = MegaState::kSilent;
  uint32_t last_rx_ms_ = 0;
  bool unanswered_ = false;        // something written since the last Mega byte
  uint32_t unanswered_since_ms_ = 0;
  uint32_t noise_window_ms_ = 0;
  bool noise_window_started_ = false;
  bool status_seen_ = false;
  uint32_t last_status_ms_ = 0;
  uint32_t last_poll_ms_ = 0;
  char last_status_[kMegaLineCut * 4 + 1] = {0};

  bool ping_started_ = false;
  uint32_t last_ping_ms_ = 0;
  uint32_t ping_id_ = 0;
  bool link_due_ = true;
  uint32_t last_link_ms_ = 0;
  // The ESP8266's ROM prints its boot log at 74880 baud: the Mega reads some 200 bytes of
  // noise without a line end, and the first line after them joined that line (error:4).
  bool line_closed_ = false;

  HubStats stats_;
  uint32_t now_ms_ = 0;  // of the current entry point, for timers started deep inside
  char out_[kOutFrameMax];
};

}  // namespace d1
}  // namespace redarm
