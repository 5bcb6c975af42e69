// The selectors' abort poll: a stop request (the kernel's `!`) ends a long search early.
#include "kinematics/kin_internal.h"

namespace redarm {
namespace kin {

namespace {
IkAbortPoll g_poll = nullptr;
bool g_latched = false;
}  // namespace

void set_ik_abort_poll(IkAbortPoll poll) {
  g_poll = poll;
  g_latched = false;
}

bool ik_abort_requested() { return g_poll != nullptr && g_poll(); }

namespace detail {

bool aborted() {
  if (!g_latched && g_poll != nullptr && g_poll()) g_latched = true;
  return g_latched;
}

void abort_reset() { g_latched = false; }

}  // namespace detail
}  // namespace kin
}  // namespace redarm
