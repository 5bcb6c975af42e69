// Per-port command processing: line assembly, numbering, table lookup, flags, replies.
#pragma once

#include <stdint.h>

#include "protocol/command_table.h"

namespace redarm {
namespace app {

void dispatch_begin();
// Reads what a port has received and runs (or keeps waiting) its command. Returns true when
// the port still has a line partly received or unread bytes (idle polls are held back then;
// a command that waits does not count).
bool dispatch_port(uint8_t port, uint32_t now_ms);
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

}  // namespace app
}  // namespace redarm
