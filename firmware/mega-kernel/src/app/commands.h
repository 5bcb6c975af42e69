// Command handlers: one per row of the command table (protocol/command_table.h).
#pragma once

#include <stdint.h>

#include "protocol/command_table.h"
#include "protocol/gcode.h"
#include "protocol/out.h"

namespace redarm {
namespace app {

// Returned by a handler that must be called again on a later loop pass (it is waiting).
constexpr proto::Err kAgain = (proto::Err)250;

struct Ctx {
  uint8_t port;
  const proto::Words& w;
  proto::Out out;        // data lines and the extra tokens of the ok
  bool first_call;       // false when called again after kAgain
  uint32_t* scratch;     // 4 words of per-port state for waiting handlers
  bool ok_started;       // the handler wrote "ok" itself (to add KEY:VALUE tokens)
  void ok_begin() {
    out.str("ok");
    ok_started = true;
  }
};

typedef proto::Err (*Handler)(Ctx& c);

#define RA_DECLARE_HANDLER(l, n, f, w, s, h) proto::Err cmd_##l##n(Ctx& c);
REDARM_COMMANDS(RA_DECLARE_HANDLER)
#undef RA_DECLARE_HANDLER

// Shared by handlers.
const char* type_text(uint8_t t);  // "RR".."LL", "ANY", "KEEP"
void print_status(proto::Out& o);  // the @status line
void print_position(proto::Out& o);  // the M114 data line

}  // namespace app
}  // namespace redarm
