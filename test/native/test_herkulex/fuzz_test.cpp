// Garbage both ways: the model survives any MCU bytes, the driver any bus bytes, and no
// S_JOG ever carries a goal outside the range the kernel gave.
#include <random>

#include "hx_bus_fixture.h"

using namespace hxtest;

namespace {

TEST(Fuzz, ModelSurvivesAnyBytes) {
  hxmodel::BusModel bus{{1, 2, 3, 4}};
  std::mt19937 rng(7);
  double t = 0;
  size_t replies = 0;
  uint8_t b;
  for (int i = 0; i < 200000; ++i) {
    t += 86e-6;
    // Mostly noise, with frame-like bursts so the parsers get past the header now and then.
    uint8_t v = (uint8_t)rng();
    if (rng() % 8 == 0) v = 0xFF;
    bus.on_mcu_byte(v, t);
    while (bus.next_reply_byte(t, &b)) ++replies;
  }
  bus.advance(t + 1);
  for (int id = 1; id <= 4; ++id) {
    hxmodel::Servo* s = bus.servo(id);
    if (!s) continue;  // an EEP write + reboot may have renamed it: also fine
    EXPECT_LE(s->calibrated_count(), 1023);
  }
  SUCCEED() << replies << " reply bytes";
}

struct DriverFuzz : BusFixture {};

TEST_F(DriverFuzz, DriverSurvivesGarbageRepliesAndNeverJogsOutOfRange) {
  cal[0].min_count = 300;
  cal[0].max_count = 700;
  ASSERT_EQ(bus.begin(&link, cal, 4, default_bus_config()), HxError::Ok);
  init_torque_on();
  bus.set_poll_period_us(1);
  std::mt19937 rng(11);
  link.on_frame = [&](const std::vector<uint8_t>& f) {
    if (f[4] != 0x06) return;
    const size_t n = (f.size() - 8) / 4;
    for (size_t i = 0; i < n; ++i) {
      const uint16_t c = get_le16(&f[8 + 4 * i]);
      const uint8_t id = f[11 + 4 * i];
      if (id == 1) {
        EXPECT_GE(c, 300);
        EXPECT_LE(c, 700);
      }
      EXPECT_LE(c, 1002);
      EXPECT_GE(c, 21);
    }
  };
  for (int round = 0; round < 200; ++round) {
    float q[4];
    for (float& v : q) v = std::uniform_real_distribution<float>(-200, 200)(rng);
    const HxError e = bus.move(q, std::uniform_real_distribution<float>(-100, 3000)(rng), us());
    EXPECT_TRUE(e == HxError::Ok || e == HxError::OutOfRange || e == HxError::BadArgument ||
                e == HxError::Faulted || e == HxError::Busy)
        << error_name(e);
    // Junk arrives on the driver's RX line besides the servos' ACKs.
    std::vector<uint8_t> junk(rng() % 40);
    for (uint8_t& b : junk) b = (rng() % 4 == 0) ? 0xFF : (uint8_t)rng();
    link.inject_rx(junk);
    run(0.01);
    if (bus.faulted() && !bus.busy()) bus.clear(us());
  }
  EXPECT_GT(count_frames(kBroadcastId, 0x06), 10u);
}

}  // namespace
