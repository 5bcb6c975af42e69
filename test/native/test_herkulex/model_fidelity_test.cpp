// The servo model against the reference's byte examples (§3.3) and the behaviours of §6.
#include <gtest/gtest.h>

#include "hx_test_util.h"

using hxmodel::BusModel;
using hxtest::collect;
using hxtest::hex;
using hxtest::send;
using hxtest::to_hex;

namespace {

// One servo at the factory ID 253, as in the manual's examples.
struct Fidelity : ::testing::Test {
  BusModel bus{{0xFD}};
  double t = 0.01;
  std::string ask(const char* frame, double wait_s = 0.005) {
    t = send(bus, hex(frame), t);
    std::vector<uint8_t> r = collect(bus, t + wait_s);
    t += wait_s;
    return to_hex(r);
  }
};

TEST_F(Fidelity, TorqueOnThenStatMatchesReference) {
  EXPECT_EQ(ask("FF FF 0A FD 03 A0 5E 34 01 60"), "");  // ACK policy 1: writes unanswered
  EXPECT_EQ(ask("FF FF 07 FD 07 FC 02"), "FF FF 09 FD 47 F2 0C 00 40");
}

TEST_F(Fidelity, LedAndPositionReadsMatchReference) {
  ask("FF FF 0A FD 03 A0 5E 34 01 60");
  // S_JOG to calibrated 543 (+10 deg) with green LED, 60 ticks, then let it arrive.
  ask("FF FF 0C FD 06 2E D0 3C 1F 02 04 FD", 1.0);
  EXPECT_EQ(ask("FF FF 0A FD 03 C0 3E 35 01 01"), "");  // LED green (already green)
  EXPECT_EQ(ask("FF FF 09 FD 04 C4 3A 35 01"), "FF FF 0C FD 44 C2 3C 35 01 01 00 42");
  bus.servo(0xFD)->set_position_junk(0x6000);  // the real capture has junk in bits 13-14
  EXPECT_EQ(ask("FF FF 09 FD 04 C8 36 3A 02"), "FF FF 0D FD 44 B2 4C 3A 02 1F 62 00 42");
  EXPECT_NEAR(bus.position_deg(0xFD), 10.075f, 1e-4);
}

TEST_F(Fidelity, ReferenceJogsMoveTheServo) {
  ask("FF FF 0A FD 03 A0 5E 34 01 60");
  ask("FF FF 0C FD 06 30 CE 3C 00 02 04 FD", 1.0);  // S_JOG 512, green
  EXPECT_EQ(bus.servo(0xFD)->calibrated_count(), 512);
  ask("FF FF 0C FD 05 32 CC 00 02 04 FD 3C", 1.0);  // I_JOG 512, green, 60 ticks
  EXPECT_EQ(bus.servo(0xFD)->calibrated_count(), 512);
  EXPECT_EQ(bus.servo(0xFD)->ram(53), 1);
  EXPECT_TRUE(bus.servo(0xFD)->in_position());
}

TEST(FidelityBus, ReferenceBroadcastJogsMoveTwoServos) {
  BusModel bus{{1, 2}};
  double t = send(bus, hex("FF FF 0A FE 03 A2 5C 34 01 60"), 0.01);  // torque on, broadcast
  t = send(bus, hex("FF FF 10 FE 06 C0 3E 3C 00 02 04 01 00 01 10 02"), t);  // S_JOG
  EXPECT_TRUE(collect(bus, t + 1.0).empty());
  EXPECT_EQ(bus.servo(1)->calibrated_count(), 512);
  EXPECT_EQ(bus.servo(2)->calibrated_count(), 256);
  EXPECT_EQ(bus.servo(1)->ram(53), 1);  // green
  EXPECT_EQ(bus.servo(2)->ram(53), 4);  // red
  // I_JOG: servo 1 to 512 in 60 ticks, servo 2 to 256 in 90 ticks.
  t = send(bus, hex("FF FF 0A FE 03 A2 5C 34 01 60"), t + 1.0);
  bus.servo(1)->set_ram(53, 0);
  t = send(bus, hex("FF FF 11 FE 05 98 66 00 02 04 01 3C 00 01 10 02 5A"), t);
  EXPECT_TRUE(collect(bus, t + 0.1).empty());
  EXPECT_EQ(bus.servo(1)->ram(53), 1);
  EXPECT_EQ(bus.servo(1)->calibrated_count(), 512);
}

TEST_F(Fidelity, ReferenceTurnJogsSpin) {
  // Mode is taken while torque is off (M-p31), then torque on and the turn jogs run.
  ask("FF FF 0C FD 06 FE 00 3C C0 02 0A FD");  // S_JOG turn 704, blue
  ask("FF FF 0A FD 03 A0 5E 34 01 60");
  EXPECT_EQ(bus.servo(0xFD)->ram(56), 1);  // Current Control Mode: turn
  ask("FF FF 0C FD 06 FE 00 3C C0 02 0A FD", 0.2);
  EXPECT_TRUE(bus.servo(0xFD)->moving());
  EXPECT_EQ(bus.servo(0xFD)->ram(53), 2);  // blue
  ask("FF FF 0C FD 05 7E 80 40 01 0A FD 3C", 0.2);  // I_JOG turn PWM 320
  EXPECT_TRUE(bus.servo(0xFD)->moving());
}

TEST_F(Fidelity, ClearStatusAndAckPolicyExamples) {
  bus.servo(0xFD)->set_ram(48, 0x10);
  bus.servo(0xFD)->set_ram(49, 0x04);
  ask("FF FF 0B FD 03 C6 38 30 02 00 00");
  EXPECT_EQ(bus.servo(0xFD)->status_error(), 0);
  EXPECT_EQ(bus.servo(0xFD)->status_detail(), 0);
  // With policy 2 the same clear is acknowledged. The policy write itself is judged under
  // the policy in force when it arrived (1), so it gets no ACK.
  EXPECT_EQ(ask("FF FF 0A FD 03 F6 08 01 01 02"), "");
  EXPECT_EQ(ask("FF FF 0B FD 03 C6 38 30 02 00 00"), "FF FF 09 FD 43 B6 48 00 00");
  // Broadcast clear: executed, never answered.
  bus.servo(0xFD)->set_ram(48, 0x10);
  EXPECT_EQ(ask("FF FF 0B FE 03 C4 3A 30 02 00 00"), "");
  EXPECT_EQ(bus.servo(0xFD)->status_error(), 0);
}

TEST_F(Fidelity, BroadcastStatIsAnsweredOtherBroadcastsAreNot) {
  EXPECT_EQ(ask("FF FF 07 FE 07 FE 00"), "FF FF 09 FD 47 B2 4C 00 00");
  EXPECT_EQ(ask("FF FF 0A FD 03 F6 08 01 01 02"), "");
  EXPECT_EQ(ask("FF FF 09 FE 04 C6 38 35 01"), "");  // broadcast read: silent even at policy 2
}

TEST_F(Fidelity, AckPolicyZeroStillAnswersStat) {
  ask("FF FF 0A FD 03 F4 0A 01 01 00");
  EXPECT_EQ(ask("FF FF 09 FD 04 C4 3A 35 01"), "");
  EXPECT_EQ(ask("FF FF 07 FD 07 FC 02"), "FF FF 09 FD 47 B2 4C 00 00");
}

TEST_F(Fidelity, ReplyTimingIsLatencyPlusWireTime) {
  t = send(bus, hex("FF FF 07 FD 07 FC 02"), t);
  const double lat = bus.servo(0xFD)->options().reply_latency_s, bt = bus.byte_time_s();
  EXPECT_NEAR(bus.next_reply_time(), t + lat + bt, 1e-12);
  uint8_t b;
  EXPECT_FALSE(bus.next_reply_byte(t + lat + bt * 0.99, &b));
  std::vector<uint8_t> r = collect(bus, t + lat + 9 * bt + 1e-9);
  EXPECT_EQ(r.size(), 9u);
  EXPECT_NEAR(bt, 10.0 / 117647.0, 1e-12);
}

}  // namespace
