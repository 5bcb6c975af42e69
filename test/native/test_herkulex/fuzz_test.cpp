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
  auto put = [&](uint8_t v) {
    t += 86e-6;
    bus.on_mcu_byte(v, t);
    while (bus.next_reply_byte(t, &b)) ++replies;
  };
  for (int i = 0; i < 20000; ++i) {
    if (rng() % 2) {  // noise, FF-heavy so the parsers get past the header now and then
      for (int k = (int)(rng() % 30); k > 0; --k) put(rng() % 4 ? (uint8_t)rng() : 0xFF);
      continue;
    }
    // A frame with valid checksums and random content: any command, address, length, value.
    std::vector<uint8_t> f = {0xFF, 0xFF, 0, (uint8_t)(rng() % 6), (uint8_t)(rng() % 14), 0, 0};
    if (f[3] == 0) f[3] = 0xFE;
    for (int k = (int)(rng() % 12); k > 0; --k) f.push_back((uint8_t)rng());
    f[2] = (uint8_t)f.size();
    uint8_t x = (uint8_t)(f[2] ^ f[3] ^ f[4]);
    for (size_t k = 7; k < f.size(); ++k) x ^= f[k];
    f[5] = (uint8_t)(x & 0xFE);
    f[6] = (uint8_t)(~x & 0xFE);
    for (uint8_t v : f) put(v);
  }
  t += 1.0;  // past any reboot and garbage timeout
  bus.advance(t);
  EXPECT_GT(replies, 0u);
  // Every servo still answers a STAT at whatever ID the noise left it (an EEP write of the ID
  // followed by a REBOOT renames it; ACK policy 0 still answers STAT).
  for (size_t i = 0; i < bus.size(); ++i) {
    hxmodel::Servo& s = bus.at(i);
    EXPECT_LE(s.calibrated_count(), 1023);
    const uint8_t id = s.id();
    const uint8_t x = (uint8_t)(7 ^ id ^ 7);
    t = send(bus, {0xFF, 0xFF, 7, id, 7, (uint8_t)(x & 0xFE), (uint8_t)(~x & 0xFE)}, t + 0.3);
    EXPECT_GE(collect(bus, t + 0.01).size(), 9u) << "servo " << i << " id " << (int)id;
    t += 0.01;
  }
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
