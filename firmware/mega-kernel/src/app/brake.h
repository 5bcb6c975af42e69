// M112's brake: sent at once, then repeated until every servo reads Brake back.
#pragma once

#include <stdint.h>

namespace redarm {
namespace app {

void brake_start();                  // M112: now, pre-empting any bus sequence
void brake_service(uint32_t now_ms);  // every loop pass: checks the last try, retries when due
void cancel_brake();                 // M17 / M18 / M999 take over the torque: retries end

}  // namespace app
}  // namespace redarm
