// The servo model's behaviours (reference §6): gating, speed, flags, policies, EEP, timing.
#include <gtest/gtest.h>
#include <math.h>

#include "herkulex/hx_codec.h"
#include "hx_test_util.h"

using namespace redarm::herkulex;
using hxmodel::BusModel;
using hxmodel::Servo;
using hxtest::collect;
using hxtest::send;
using hxtest::to_hex;

namespace {

struct Model : ::testing::Test {
  BusModel bus{{1, 2, 3, 4}};
  double t = 0.01;
  uint8_t f[256];
  std::vector<uint8_t> frame(BuildResult r) { return std::vector<uint8_t>(f, f + r.size); }
  std::vector<uint8_t> tx(BuildResult r, double wait_s = 0.005) {
    t = send(bus, frame(r), t);
    std::vector<uint8_t> out = collect(bus, t + wait_s);
    t += wait_s;
    return out;
  }
  void torque(uint8_t id, Torque v) { tx(build_torque(f, sizeof f, id, v)); }
  void jog(uint8_t id, uint16_t goal, uint8_t ticks) {
    JogTag tag = {goal, 0, id, 0};
    tx(build_s_jog(f, sizeof f, kBroadcastId, ticks, &tag, 1));
  }
  void wait(double s) {
    t += s;
    bus.advance(t);
  }
  Servo& s(int id) { return *bus.servo(id); }
};

TEST_F(Model, JogsNeedTorqueOn) {
  jog(1, 700, 10);  // torque free at power-up
  wait(1);
  EXPECT_EQ(s(1).calibrated_count(), 512);
  torque(1, Torque::Brake);
  jog(1, 700, 10);
  wait(1);
  EXPECT_EQ(s(1).calibrated_count(), 512);
  torque(1, Torque::On);
  jog(1, 700, 10);
  wait(1);
  EXPECT_EQ(s(1).calibrated_count(), 700);
}

TEST_F(Model, PlaytimeAndMaximumSpeed) {
  torque(1, Torque::On);
  jog(1, 512 + 185, 60);  // 60 deg in 672 ms: slower than the limit, takes the playtime
  const double t0 = t - 0.005;
  wait(0.672 - 0.01);
  EXPECT_TRUE(s(1).moving());
  EXPECT_FALSE(s(1).in_position());
  wait(0.02);
  EXPECT_FALSE(s(1).moving());
  EXPECT_TRUE(s(1).in_position());
  EXPECT_NEAR(t - t0, 0.68, 0.02);
  // 90 deg with playtime 0: as fast as the servo goes, 0.166 s per 60 deg = 0.249 s.
  jog(1, 512 + 185 - 277, 0);
  wait(0.24 - 0.005);
  EXPECT_TRUE(s(1).moving());
  wait(0.02);
  EXPECT_FALSE(s(1).moving());
  EXPECT_EQ(s(1).calibrated_count(), 420);
}

TEST_F(Model, AccelerationProfileStartsSlow) {
  torque(1, Torque::On);
  jog(1, 812, 100);  // 1.12 s, accel ratio 25 % capped at 504 ms -> 280 ms ramps
  const double t0 = t - 0.005;
  bus.advance(t0 + 0.1);
  const double early = s(1).exact_position_count() - 512;
  bus.advance(t0 + 0.56);
  const double mid = s(1).exact_position_count() - 512;
  EXPECT_LT(early, 300 * 0.1 / 1.12 * 0.6);  // well behind a constant-speed move
  EXPECT_NEAR(mid, 150, 2);                  // symmetric profile: half way at half time
  t = t0 + 0.6;
  s(2).options().acceleration_profile = false;
  torque(2, Torque::On);
  jog(2, 812, 100);
  bus.advance(t - 0.005 + 0.56);
  EXPECT_NEAR(s(2).exact_position_count() - 512, 150, 2);
  // Acceleration Ratio 0 (RAM 8), as a streaming kernel may set it: constant speed.
  t += 1.2;
  const uint8_t zero = 0;
  tx(build_ram_write(f, sizeof f, 3, ram::kAccelerationRatio, &zero, 1));
  torque(3, Torque::On);
  jog(3, 812, 100);
  bus.advance(t - 0.005 + 0.112);
  EXPECT_NEAR(s(3).exact_position_count() - 512, 30, 1);  // a tenth of the way at a tenth
}

TEST_F(Model, PositionIsQuantisedToCounts) {
  torque(1, Torque::On);
  jog(1, 600, 50);
  bus.advance(t + 0.3);
  const float d = s(1).position_deg();
  EXPECT_FLOAT_EQ(d, (s(1).calibrated_count() - 512) * 0.325f);
  EXPECT_NE(s(1).exact_position_count(), floor(s(1).exact_position_count()));
}

TEST_F(Model, OnlyOwnIdAndBroadcastAreProcessed) {
  torque(2, Torque::On);
  EXPECT_EQ(s(1).torque(), 0);
  EXPECT_EQ(s(2).torque(), 0x60);
  tx(build_torque(f, sizeof f, kBroadcastId, Torque::On));
  for (int id = 1; id <= 4; ++id) EXPECT_EQ(s(id).torque(), 0x60);
  JogTag tags[2] = {{300, 0, 3, 0}, {400, 0, 9, 0}};  // one tag for us, one for nobody
  tx(build_s_jog(f, sizeof f, kBroadcastId, 10, tags, 2));
  wait(0.5);
  EXPECT_EQ(s(3).calibrated_count(), 300);
  EXPECT_EQ(s(4).calibrated_count(), 512);
}

TEST_F(Model, IJogHasAPlaytimePerServo) {
  tx(build_torque(f, sizeof f, kBroadcastId, Torque::On));
  JogTag tags[2] = {{600, 0, 1, 20}, {600, 0, 2, 80}};
  tx(build_i_jog(f, sizeof f, kBroadcastId, tags, 2), 0.3);
  EXPECT_FALSE(s(1).moving());
  EXPECT_TRUE(s(2).moving());
  wait(0.7);
  EXPECT_EQ(s(2).calibrated_count(), 600);
}

TEST_F(Model, BadChecksumIsNotExecutedNorAnsweredButLatched) {
  std::vector<uint8_t> fr = frame(build_torque(f, sizeof f, 1, Torque::On));
  fr[9] = 0x40;  // torque value changed, checksums not
  t = send(bus, fr, t);
  EXPECT_TRUE(collect(bus, t + 0.005).empty());
  EXPECT_EQ(s(1).torque(), 0);
  EXPECT_EQ(s(1).status_error(), kErrInvalidPacket);
  EXPECT_EQ(s(1).status_detail(), kDetChecksumError);
  EXPECT_EQ(s(2).status_error(), 0);  // not addressed to it
  t += 0.01;
  std::vector<uint8_t> ack = tx(build_stat(f, sizeof f, 1));
  ASSERT_EQ(ack.size(), 9u);
  EXPECT_EQ(ack[7], kErrInvalidPacket);
  EXPECT_EQ(ack[8], kDetChecksumError);
  s(1).options().reply_on_invalid = true;  // the [INF] switch
  t = send(bus, fr, t);
  EXPECT_EQ(collect(bus, t + 0.005).size(), 9u);
}

TEST_F(Model, BitZeroCorruptionIsInvisible) {
  std::vector<uint8_t> fr = frame(build_ram_write(f, sizeof f, 1, ram::kTorqueControl,
                                                  (const uint8_t*)"\x00", 1));
  fr[7] = ram::kLedControl;  // 0x34 -> 0x35: same checksums (§1)
  const uint8_t green = 0;
  (void)green;
  s(1).set_ram(53, 7);
  t = send(bus, fr, t);
  bus.advance(t + 0.001);
  EXPECT_EQ(s(1).ram(53), 0);  // the LED write was executed instead
  EXPECT_EQ(s(1).status_error(), 0);
}

TEST_F(Model, UnknownCommandAndRangeErrors) {
  const uint8_t d[2] = {0, 0};
  tx(build_packet(f, sizeof f, 1, 0x0C, d, 2));  // CALSET: not a DRS-0101 command
  EXPECT_EQ(s(1).status_error(), kErrInvalidPacket);
  EXPECT_EQ(s(1).status_detail(), kDetUnknownCommand);
  tx(build_clear_status(f, sizeof f, 1));
  EXPECT_TRUE(tx(build_ram_read(f, sizeof f, 1, 70, 8)).empty());  // 70 + 8 > 74
  EXPECT_EQ(s(1).status_detail(), kDetExceedRegRange);
  tx(build_clear_status(f, sizeof f, 1));
  const uint8_t v = 9;
  tx(build_ram_write(f, sizeof f, 1, ram::kVoltage, &v, 1));  // read-only
  EXPECT_EQ(s(1).status_detail(), kDetExceedRegRange);
  EXPECT_NE(s(1).ram(ram::kVoltage), 9);
  tx(build_clear_status(f, sizeof f, 1));
  EXPECT_EQ(tx(build_ram_read(f, sizeof f, 1, 0, 74), 0.02).size(), 11u + 74);  // whole map
}

TEST_F(Model, ReadOnlyDetailBitsIgnoreWrites) {
  torque(1, Torque::On);
  const uint8_t d[2] = {0, 0xFF};
  tx(build_ram_write(f, sizeof f, 1, ram::kStatusError, d, 2));
  EXPECT_EQ(s(1).status_detail(), 0x3C | kDetMotorOn);  // clearable bits set, RO live
  tx(build_clear_status(f, sizeof f, 1));
  EXPECT_EQ(s(1).status_detail(), kDetMotorOn);
}

TEST_F(Model, TorquePolicyReleasesAndRefuses) {
  torque(1, Torque::On);
  jog(1, 900, 100);
  wait(0.3);
  s(1).schedule_condition(kErrOverload, t, t);
  wait(0.001);
  EXPECT_EQ(s(1).torque(), 0);
  EXPECT_FALSE(s(1).moving());
  EXPECT_EQ(s(1).ram(ram::kLedControl), 0x04);  // alarm LED red
  const double held = s(1).exact_position_count();
  torque(1, Torque::On);  // refused while the error is set
  EXPECT_EQ(s(1).torque(), 0);
  tx(build_clear_status(f, sizeof f, 1));
  EXPECT_EQ(s(1).torque(), 0);  // never re-enabled by itself
  torque(1, Torque::On);
  EXPECT_EQ(s(1).torque(), 0x60);
  EXPECT_EQ(s(1).exact_position_count(), held);
  // A policy without overload keeps torque on.
  const uint8_t pol = 0x01;
  tx(build_ram_write(f, sizeof f, 2, ram::kTorquePolicy, &pol, 1));
  torque(2, Torque::On);
  s(2).schedule_condition(kErrOverload, t, t);
  wait(0.001);
  EXPECT_EQ(s(2).torque(), 0x60);
}

TEST_F(Model, PersistingConditionReassertsAfterTheAdcPeriod) {
  s(1).schedule_condition(kErrTemperature, t, t + 5);
  wait(0.001);
  tx(build_clear_status(f, sizeof f, 1));
  EXPECT_EQ(s(1).status_error(), 0);
  wait(0.45);
  EXPECT_EQ(s(1).status_error(), 0);
  wait(0.1);  // ADC fault check period 0x2D = 504 ms
  EXPECT_EQ(s(1).status_error(), kErrTemperature);
  s(2).options().persisting_conditions_reassert = false;
  s(2).schedule_condition(kErrTemperature, t, t + 5);
  wait(0.001);
  tx(build_clear_status(f, sizeof f, 2));
  wait(1);
  EXPECT_EQ(s(2).status_error(), 0);
}

TEST_F(Model, OutOfRangeGoalSwitch) {
  tx(build_torque(f, sizeof f, kBroadcastId, Torque::On));
  jog(1, 1010, 10);
  wait(0.5);
  EXPECT_EQ(s(1).calibrated_count(), 1002);
  EXPECT_EQ(s(1).status_error(), kErrPotLimit);
  s(2).options().out_of_range = hxmodel::OutOfRangeGoal::Ignore;
  jog(2, 5, 10);
  wait(0.5);
  EXPECT_EQ(s(2).calibrated_count(), 512);
  s(3).options().out_of_range = hxmodel::OutOfRangeGoal::Clamp;
  jog(3, 5, 10);
  wait(0.5);
  EXPECT_EQ(s(3).calibrated_count(), 21);
  EXPECT_EQ(s(3).status_error(), 0);
}

TEST_F(Model, GarbageTimeoutDropsAPartialFrame) {
  std::vector<uint8_t> fr = frame(build_torque(f, sizeof f, 1, Torque::On));
  t = send(bus, std::vector<uint8_t>(fr.begin(), fr.begin() + 6), t);
  wait(0.19);
  EXPECT_EQ(s(1).status_error(), 0);
  wait(0.02);  // 18 ticks = 201.6 ms
  EXPECT_EQ(s(1).status_error(), kErrInvalidPacket);
  EXPECT_EQ(s(1).status_detail() & kDetGarbage, kDetGarbage);
  torque(1, Torque::On);  // the next frame is parsed from a clean start
  EXPECT_EQ(s(1).torque(), 0x60);
}

TEST_F(Model, EepWritesTakeEffectAfterRebootAndRollbackRestores) {
  const uint8_t new_id = 9;
  tx(build_eep_write(f, sizeof f, 1, 6, &new_id, 1));
  EXPECT_EQ(s(1).id(), 1);
  EXPECT_EQ(s(1).eep(6), 9);
  tx(build_reboot(f, sizeof f, 1));
  EXPECT_TRUE(tx(build_stat(f, sizeof f, 1)).empty());  // rebooting: deaf
  wait(0.1);
  EXPECT_EQ(bus.servo(9) != nullptr, true);
  EXPECT_TRUE(tx(build_stat(f, sizeof f, 1)).empty());
  EXPECT_EQ(tx(build_stat(f, sizeof f, 9)).size(), 9u);
  tx(build_rollback(f, sizeof f, 9, false, true));
  tx(build_reboot(f, sizeof f, 9));
  wait(0.2);
  EXPECT_NE(bus.servo(0xFD), nullptr);  // factory ID
  const uint8_t v = 1;
  tx(build_eep_write(f, sizeof f, 0xFD, 0, &v, 1));  // model number: read-only
  EXPECT_EQ(bus.servo(0xFD)->status_detail(), kDetExceedRegRange);
  std::vector<uint8_t> r = tx(build_eep_read(f, sizeof f, 0xFD, 0, 4));
  EXPECT_EQ(to_hex(std::vector<uint8_t>(r.begin() + 9, r.begin() + 13)), "01 01 00 90");
}

TEST_F(Model, AckPolicyChangeCanLagBehindStats) {
  s(1).options().ack_policy_lag_stats = 3;  // §6 #15c, off by default
  const uint8_t none = 0;
  tx(build_ram_write(f, sizeof f, 1, ram::kAckPolicy, &none, 1));
  EXPECT_EQ(tx(build_ram_read(f, sizeof f, 1, ram::kLedControl, 1)).size(), 12u);  // still 1
  for (int i = 0; i < 3; ++i) EXPECT_EQ(tx(build_stat(f, sizeof f, 1)).size(), 9u);
  EXPECT_TRUE(tx(build_ram_read(f, sizeof f, 1, ram::kLedControl, 1)).empty());  // now 0
}

TEST_F(Model, RamRevertsOnRebootAndTickCounts) {
  const uint8_t pol = 2;
  tx(build_ram_write(f, sizeof f, 1, ram::kAckPolicy, &pol, 1));
  EXPECT_EQ(s(1).ram(ram::kAckPolicy), 2);
  tx(build_reboot(f, sizeof f, 1));
  wait(0.2);
  EXPECT_EQ(s(1).ram(ram::kAckPolicy), 1);
  bus.advance(11.2e-3 * 300.5);
  EXPECT_EQ(s(1).ram(ram::kTick), 300 % 256);
}

TEST_F(Model, BroadcastStatRepliesCollide) {
  t = send(bus, frame(build_stat(f, sizeof f, kBroadcastId)), t);
  std::vector<uint8_t> r = collect(bus, t + 0.005);
  ASSERT_EQ(r.size(), 9u);  // four ACKs on top of each other
  EXPECT_EQ(r[3], 1 & 2 & 3 & 4);
  uint8_t buf[16];
  Parser p(buf, sizeof buf);
  ParseEvent last = ParseEvent::None;
  for (uint8_t b : r) last = p.feed(b);
  EXPECT_NE(last, ParseEvent::Packet);
  for (int id = 1; id <= 4; ++id) s(id).options().collide_replies = false;
  t += 0.01;
  t = send(bus, frame(build_stat(f, sizeof f, kBroadcastId)), t);
  EXPECT_EQ(collect(bus, t + 0.01).size(), 36u);  // serialised instead
}

TEST_F(Model, ModeChangesOnlyWithTorqueOff) {
  JogTag turn = {500, kSetTurnMode, 1, 0};
  tx(build_s_jog(f, sizeof f, kBroadcastId, 0, &turn, 1));  // torque off: mode taken
  torque(1, Torque::On);
  EXPECT_EQ(s(1).ram(ram::kCurrentControlMode), 1);
  tx(build_s_jog(f, sizeof f, kBroadcastId, 0, &turn, 1));
  wait(0.1);
  EXPECT_TRUE(s(1).moving());
  JogTag pos = {600, 0, 1, 0};
  tx(build_s_jog(f, sizeof f, kBroadcastId, 10, &pos, 1));  // position jog in turn mode: ignored
  EXPECT_EQ(s(1).ram(ram::kCurrentControlMode), 1);
}

TEST_F(Model, FaultSpecsAndInject) {
  std::string err;
  EXPECT_TRUE(bus.apply_fault("overload:1@2.5", t, &err)) << err;
  EXPECT_TRUE(bus.apply_fault("overtemp:4@3-8", t, &err)) << err;
  EXPECT_TRUE(bus.apply_fault("push:2:15@1-3", t, &err)) << err;
  EXPECT_TRUE(bus.apply_fault("corrupt:3:0.1", t, &err)) << err;
  EXPECT_FALSE(bus.apply_fault("corrupt:3:2", t, &err));
  EXPECT_FALSE(bus.apply_fault("overload:7", t, &err));
  EXPECT_NE(err.find("no servo"), std::string::npos);
  EXPECT_FALSE(bus.apply_fault("melt:1", t, &err));
  EXPECT_FALSE(bus.apply_fault("overload:1@x", t, &err));
  bus.advance(2.6);
  EXPECT_EQ(s(1).status_error(), kErrOverload);
  bus.advance(3.1);
  EXPECT_EQ(s(4).status_error(), kErrTemperature);
  EXPECT_GT(s(4).ram(ram::kTemperature), s(4).ram(ram::kMaxTemperature));
  char msg[80];
  EXPECT_TRUE(bus.inject(1, "silent", 1, 3.2, msg, sizeof msg));
  EXPECT_FALSE(bus.inject(9, "silent", 1, 3.2, msg, sizeof msg));
  EXPECT_FALSE(bus.inject(1, "melt", 1, 3.2, msg, sizeof msg));
  double tt = send(bus, frame(build_stat(f, sizeof f, 2)), 3.3);
  EXPECT_TRUE(collect(bus, tt + 0.005).empty());
  EXPECT_TRUE(bus.inject(1, "clear", 0, 3.4, msg, sizeof msg));
  tt = send(bus, frame(build_stat(f, sizeof f, 2)), 3.5);
  EXPECT_EQ(collect(bus, tt + 0.005).size(), 9u);
}

}  // namespace
