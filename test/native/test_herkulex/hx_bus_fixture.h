// A Bus driving four model servos in native simulated time (20 us steps).
#pragma once

#include <gtest/gtest.h>
#include <math.h>

#include <functional>

#include "herkulex/hx_bus.h"
#include "hx_sim_link.h"
#include "hx_test_util.h"

namespace hxtest {

using namespace redarm::herkulex;

struct BusFixture : ::testing::Test {
  hxmodel::BusModel model{{1, 2, 3, 4}};
  SimLink link{model};
  Bus bus;
  JointCal cal[4];
  double t = 0;          // simulated seconds
  uint32_t t0_us = 0;    // the driver's clock at t = 0 (tests of the 32-bit wrap move it)
  double step_s = 20e-6;

  void SetUp() override {
    for (int i = 0; i < 4; ++i) cal[i] = JointCal{(uint8_t)(i + 1), 1, 0.0f, 21, 1002};
    ASSERT_EQ(bus.begin(&link, cal, 4, default_bus_config()), HxError::Ok);
  }
  uint32_t us() const { return (uint32_t)(t0_us + (uint32_t)llround(t * 1e6)); }
  void run(double dt_s) {
    const double end = t + dt_s;
    while (t < end) {
      t += step_s;
      link.step(t);
      bus.update(us());
    }
  }
  bool run_until(const std::function<bool()>& done, double max_s) {
    const double end = t + max_s;
    while (t < end) {
      if (done()) return true;
      run(step_s);
    }
    return done();
  }
  void wait_idle() { ASSERT_TRUE(run_until([&] { return !bus.busy(); }, 1.0)); }
  void init_torque_on() {
    ASSERT_EQ(bus.start_init(us()), HxError::Ok);
    wait_idle();
    ASSERT_EQ(bus.result(), HxError::Ok);
    ASSERT_EQ(bus.set_torque(Torque::On, us()), HxError::Ok);
    wait_idle();
    ASSERT_EQ(bus.result(), HxError::Ok);
  }
  size_t count_frames(uint8_t id, uint8_t cmd, int addr = -1) const {
    size_t n = 0;
    for (const auto& f : link.frames)
      if (f[3] == id && f[4] == cmd && (addr < 0 || (f.size() > 7 && f[7] == addr))) ++n;
    return n;
  }
  static uint16_t count_of(float servo_deg) { return (uint16_t)lroundf(servo_deg / 0.325f + 512); }
};

}  // namespace hxtest
