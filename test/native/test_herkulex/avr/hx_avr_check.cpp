// The bus driver on a real ATmega2560 build (Arduino core, Serial1) for `make bench-herkulex`:
// run on the virtual robot with the servo models, it reports on USB what happened and the
// simulator's --profile times its entry points cycle-exactly.
#include <Arduino.h>

#include "herkulex/hx_bus.h"

using namespace redarm::herkulex;

namespace {

struct Serial1Link : ByteLink {
  void write(const uint8_t* b, uint8_t n) override { Serial1.write(b, n); }
  bool read(uint8_t* b) override {
    const int c = Serial1.read();
    if (c < 0) return false;
    *b = (uint8_t)c;
    return true;
  }
};

Serial1Link link;
Bus bus;
uint8_t stage = 0;
uint32_t t_stage_us = 0;
const float kTarget[4] = {30, -45, 60, -10};

void report(const char* what, HxError e) {
  Serial.print(what);
  Serial.print(' ');
  Serial.println(error_name(e));
}

}  // namespace

void setup() {
  Serial.begin(115200);
  Serial1.begin(115200);
  delay(150);  // the servos boot
  const JointCal cal[4] = {
      {1, 1, 0, 21, 1002}, {2, 1, 0, 21, 1002}, {3, 1, 0, 21, 1002}, {4, 1, 0, 21, 1002}};
  report("begin", bus.begin(&link, cal, 4, default_bus_config()));
  Serial.print("bus_ram ");
  Serial.println((unsigned)sizeof(Bus));
  bus.start_init(micros());
}

void loop() {
  const uint32_t now = micros();
  bus.update(now);
  Fault f;
  while (bus.take_fault(&f)) {
    Serial.print("fault ");
    Serial.print(f.id);
    Serial.print(' ');
    Serial.println(error_name(f.error));
    if (stage == 3) {
      bus.stop(now);
      stage = 4;
    }
  }
  switch (stage) {
    case 0:
      if (bus.busy()) break;
      report("init", bus.result());
      bus.set_torque(Torque::On, now);
      stage = 1;
      break;
    case 1:
      if (bus.busy()) break;
      report("torque", bus.result());
      bus.set_poll_period_us(1);
      report("move", bus.move(kTarget, 1000, now));
      t_stage_us = now;
      stage = 2;
      break;
    case 2:
      if (now - t_stage_us < 1200000UL) break;
      for (uint8_t j = 0; j < 4; ++j) {
        Serial.print("pos ");
        Serial.print(j);
        Serial.print(' ');
        Serial.print(bus.position_deg(j));
        Serial.print(' ');
        Serial.println(bus.in_position(j) ? 1 : 0);
      }
      stage = 3;  // the script injects an overload now; the fault handler stops
      break;
    case 4:
      if (bus.busy()) break;
      report("clear", bus.clear(now));
      stage = 5;
      break;
    case 5:
      if (bus.busy()) break;
      report("cleared", bus.result());
      bus.set_torque(Torque::On, now);
      stage = 6;
      break;
    case 6:
      if (bus.busy()) break;
      report("torque_again", bus.result());
      Serial.print("stats requests ");
      Serial.print(bus.stats().requests);
      Serial.print(" replies ");
      Serial.print(bus.stats().replies);
      Serial.print(" timeouts ");
      Serial.println(bus.stats().timeouts);
      Serial.println("done");
      stage = 7;
      break;
    default:
      break;
  }
}
