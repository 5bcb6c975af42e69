// Per-port command processing: line assembly, numbering, table lookup, flags, replies.
#pragma once

#include <stdint.h>

#include "board/serial.h"
#include "protocol/command_table.h"
#include "protocol/out.h"

namespace redarm {
namespace app {

void dispatch_begin();
// Reads what a port has received and runs (or keeps waiting) its command. Returns true when
// the port still has a line partly received or unread bytes (idle polls are held back then;
// a command that waits does not count).
bool dispatch_port(uint8_t port, uint32_t now_ms);
// Reads the ports whose receive interrupt took a line end since they were last read (and
// that wait on no command): called between the stages of a pass for an idle arm, so a G0's
// newline is taken within a stage (~0.03 ms) rather than at the pass's next dispatch_port.
void dispatch_line_ends(uint32_t now_ms);
inline bool dispatch_line_end_seen() {
  return board::serial_line_end(board::kPortUsb) || board::serial_line_end(board::kPortWifi);
}
// A stop aborts the waiting commands (they get error:26).
void dispatch_abort_waiting();
// Statistics for M122.
struct PortStats {
  uint32_t lines;
  uint32_t errors;
  uint32_t resends;
  uint32_t last_n;
  bool numbered;
};
const PortStats& port_stats(uint8_t port);
void set_line_number(uint8_t port, uint32_t n);  // M110
// An error code's text, as its error: reply and @error have it.
void print_err_text(proto::Out& o, proto::Err e);

}  // namespace app
}  // namespace redarm
