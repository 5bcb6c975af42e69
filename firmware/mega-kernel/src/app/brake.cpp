// M112's brake, made reliable: a Brake sequence can fail to verify (a servo that missed the
// write, a cable that came back, a sequence that pre-empted it), so it is repeated, quickly
// at first, then once a second for as long as nothing else takes over the torque.
#include "app/brake.h"

#include "app/servo_io.h"
#include "board/clock.h"
#include "board/pgm.h"
#include "protocol/out.h"

namespace redarm {
namespace app {
namespace {

constexpr uint16_t kBrakeFastTries = 10;
constexpr uint32_t kBrakeFastMs = 100;
constexpr uint32_t kBrakeSlowMs = 1000;

uint16_t attempts;  // Brake sequences started; 0 = none wanted
uint32_t last_ms;   // when the last one started
bool running;       // that sequence has not finished yet

}  // namespace

void brake_start() {
  attempts = 1;
  running = bus().set_torque(herkulex::Torque::Brake, board::micros_now()) == herkulex::HxError::Ok;
  last_ms = board::millis_now();
}

void brake_service(uint32_t now_ms) {
  if (!attempts) return;
  herkulex::Bus& b = bus();
  if (b.busy()) return;  // ours (or another command's sequence) is still running
  if (running) {
    running = false;
    if (b.result() == herkulex::HxError::Ok) {  // every servo read Brake back
      attempts = 0;
      return;
    }
    if (attempts == 1) {  // the first did not verify: say so once
      proto::Out(proto::kToBoth).pstr(RA_PSTR("@warn brake:retrying result:"))
          .str(herkulex::error_name(b.result())).end();
    }
  }
  const uint32_t every = attempts < kBrakeFastTries ? kBrakeFastMs : kBrakeSlowMs;
  if (now_ms - last_ms < every) return;
  if (b.set_torque(herkulex::Torque::Brake, board::micros_now()) != herkulex::HxError::Ok) return;
  running = true;
  last_ms = now_ms;
  if (attempts < 0xFFFF) ++attempts;
}

void cancel_brake() {
  attempts = 0;
  running = false;
}

}  // namespace app
}  // namespace redarm
