// The driver against the model: init, torque, synchronised S_JOG, validation, calibration, stop.
#include "hx_bus_fixture.h"

using namespace hxtest;

namespace {

TEST_F(BusFixture, InitSetsAckPolicyClearsStatusAndBrakes) {
  model.servo(2)->set_ram(48, 0x10);  // a stale overload from before the kernel's reset
  model.servo(3)->set_ram(1, 2);      // ACK policy 2 left over: the extra ACKs must not confuse us
  model.servo(4)->set_ram(20, 100);   // servo 4's own Min Position is narrower than ours
  ASSERT_EQ(bus.start_init(us()), HxError::Ok);
  EXPECT_TRUE(bus.busy());
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::Ok);
  EXPECT_TRUE(bus.ready());
  for (int id = 1; id <= 4; ++id) {
    hxmodel::Servo* s = model.servo(id);
    EXPECT_EQ(s->ram(1), 1) << id;
    EXPECT_EQ(s->status_error(), 0) << id;
    EXPECT_EQ(s->torque(), 0x40) << id;
    EXPECT_EQ(bus.servo((uint8_t)(id - 1)).torque, 0x40);
    EXPECT_TRUE(bus.servo((uint8_t)(id - 1)).seen);
  }
  EXPECT_EQ(bus.servo(3).min_count, 100);
  EXPECT_EQ(bus.servo(0).min_count, 21);
  EXPECT_EQ(to_hex(link.frames[0]), "FF FF 0A 01 03 08 F6 01 01 01");  // ACK policy 1 to ID 1
  EXPECT_FALSE(bus.faulted());
  EXPECT_EQ(bus.stats().timeouts, 0u);
}

TEST_F(BusFixture, InitReportsAMissingServo) {
  model.servo(3)->set_disconnected(true);
  ASSERT_EQ(bus.start_init(us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::NoReply);
  EXPECT_FALSE(bus.ready());
  EXPECT_EQ(count_frames(3, 0x04, ram::kMaxTemperature), 3u);  // limits read: 1 try + 2 retries
  Fault f;
  ASSERT_TRUE(bus.take_fault(&f));
  EXPECT_EQ(f.joint, 2);
  EXPECT_EQ(f.id, 3);
  EXPECT_EQ(f.error, HxError::NoReply);
  EXPECT_FALSE(bus.take_fault(&f));  // reported once
  const float q[4] = {0, 0, 0, 0};
  EXPECT_EQ(bus.move(q, 500, us()), HxError::NotReady);
  EXPECT_EQ(bus.servo(0).fault, HxError::Ok);  // the others are fine
}

TEST_F(BusFixture, InitAgainRecoversAServoThatWasSilentAtTheFirst) {
  model.servo(2)->set_silent(true);  // e.g. powered after the Mega
  ASSERT_EQ(bus.start_init(us()), HxError::Ok);
  wait_idle();
  ASSERT_EQ(bus.result(), HxError::NoReply);
  ASSERT_EQ(bus.servo(1).fault, HxError::NoReply);
  model.servo(2)->set_silent(false);
  ASSERT_EQ(bus.start_init(us()), HxError::Ok);  // what M999 does when the bus is not ready
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::Ok);
  EXPECT_TRUE(bus.ready());
  EXPECT_FALSE(bus.faulted());  // the first init's no_reply is not latched forever
  ASSERT_EQ(bus.set_torque(Torque::On, us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::Ok);
}

TEST_F(BusFixture, InitReadsTheServosAlarmLimits) {
  model.servo(3)->set_ram(ram::kMaxTemperature, 0x90);  // this servo's own, lower limit
  ASSERT_EQ(bus.start_init(us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.servo(2).max_temperature_raw, 0x90);
  EXPECT_EQ(bus.servo(0).max_temperature_raw, 0xDE);
  EXPECT_EQ(bus.servo(0).min_voltage_raw, 0x5B);
  EXPECT_EQ(bus.servo(0).max_voltage_raw, 0x89);
  EXPECT_EQ(bus.servo(3).min_count, 21);  // the range, from the same read
  EXPECT_EQ(bus.servo(3).max_count, 1002);
}

TEST_F(BusFixture, TorqueOffWorksAfterAFailedInitAndPreemptsASequence) {
  model.servo(2)->set_disconnected(true);
  ASSERT_EQ(bus.start_init(us()), HxError::Ok);
  wait_idle();
  ASSERT_FALSE(bus.ready());
  EXPECT_EQ(bus.set_torque(Torque::On, us()), HxError::NotReady);
  ASSERT_EQ(bus.set_torque(Torque::Free, us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(model.servo(1)->torque(), 0x00);
  model.servo(2)->set_disconnected(false);
  ASSERT_EQ(bus.start_init(us()), HxError::Ok);
  run(0.001);
  ASSERT_TRUE(bus.busy());
  ASSERT_EQ(bus.set_torque(Torque::Free, us()), HxError::Ok);  // no Busy for letting go
  wait_idle();
  for (int id = 1; id <= 4; ++id) EXPECT_EQ(model.servo(id)->torque(), 0x00) << id;
}

TEST_F(BusFixture, SynchronisedMoveIsOneBroadcastSJog) {
  init_torque_on();
  const size_t before = link.frames.size();
  const float q[4] = {30.0f, -45.0f, 60.0f, -10.0f};
  ASSERT_EQ(bus.move(q, 1000.0f, us()), HxError::Ok);
  run(0.005);
  ASSERT_EQ(link.frames.size(), before + 1);
  uint8_t expect[32];
  JogTag tags[4];
  for (int i = 0; i < 4; ++i) tags[i] = JogTag{count_of(q[i]), kSetLedGreen, (uint8_t)(i + 1), 0};
  BuildResult r = build_s_jog(expect, sizeof expect, kBroadcastId, 89, tags, 4);  // 1000/11.2
  EXPECT_EQ(to_hex(link.frames.back()), to_hex(expect, r.size));
  // Halfway, every joint has covered the same fraction of its path: they arrive together.
  run(0.5 - 0.005);
  double frac[4];
  for (int i = 0; i < 4; ++i) {
    frac[i] = (model.servo(i + 1)->exact_position_count() - 512.0) / (count_of(q[i]) - 512.0);
    EXPECT_TRUE(model.servo(i + 1)->moving());
  }
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(frac[i], frac[0], 0.01);
  EXPECT_GT(frac[0], 0.3);
  EXPECT_LT(frac[0], 0.7);
  run(89 * 0.0112 - 0.5 + 0.01);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(model.servo(i + 1)->calibrated_count(), count_of(q[i]));
    EXPECT_TRUE(model.servo(i + 1)->in_position());
  }
}

TEST_F(BusFixture, MoveValidatesEverythingBeforeSending) {
  const float q0[4] = {0, 0, 0, 0};
  EXPECT_EQ(bus.move(q0, 100, us()), HxError::NotReady);
  ASSERT_EQ(bus.start_init(us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.move(q0, 100, us()), HxError::TorqueOff);  // init leaves the brake on
  ASSERT_EQ(bus.set_torque(Torque::On, us()), HxError::Ok);
  EXPECT_EQ(bus.move(q0, 100, us()), HxError::Busy);
  wait_idle();
  const size_t before = link.frames.size();
  const float nan4[4] = {0, NAN, 0, 0};
  EXPECT_EQ(bus.move(nan4, 100, us()), HxError::BadArgument);
  const float far[4] = {0, 0, 200.0f, 0};
  EXPECT_EQ(bus.move(far, 100, us()), HxError::OutOfRange);
  const float edge_out[4] = {-159.8f, 0, 0, 0};  // count 20.3: below the calibrated 21
  EXPECT_EQ(bus.move(edge_out, 100, us()), HxError::OutOfRange);
  EXPECT_EQ(bus.move(q0, -1.0f, us()), HxError::BadArgument);
  EXPECT_EQ(bus.move(q0, 2851.0f, us()), HxError::BadArgument);  // beyond 254 ticks
  EXPECT_EQ(bus.move(q0, NAN, us()), HxError::BadArgument);
  run(0.01);
  EXPECT_EQ(link.frames.size(), before);  // nothing went out
  const float edge_in[4] = {-159.575f, 159.25f, 0, 0};  // exactly counts 21 and 1002
  EXPECT_EQ(bus.move(edge_in, 2844.8f, us()), HxError::Ok);
  run(0.01);
  ASSERT_EQ(link.frames.size(), before + 1);
  const std::vector<uint8_t>& f = link.frames.back();
  EXPECT_EQ(f[7], 254);
  EXPECT_EQ(get_le16(&f[8]), 21);
  EXPECT_EQ(get_le16(&f[12]), 1002);
}

TEST_F(BusFixture, CalibrationMapsJointToServoAngles) {
  cal[1] = JointCal{2, -1, 10.0f, 21, 1002};
  ASSERT_EQ(bus.begin(&link, cal, 4, default_bus_config()), HxError::Ok);
  init_torque_on();
  const float q[4] = {0, 20.0f, 0, 0};  // servo angle -20 + 10 = -10 deg
  ASSERT_EQ(bus.move(q, 300, us()), HxError::Ok);
  bus.set_poll_period_us(1);
  run(0.5);
  EXPECT_EQ(model.servo(2)->calibrated_count(), count_of(-10.0f));
  EXPECT_NEAR(bus.position_deg(1), 20.0f, 0.33f);
  EXPECT_NEAR(bus.count_to_joint(1, count_of(-10.0f)), 20.0f, 0.33f);
}

TEST_F(BusFixture, StopHoldsWhereTheServosAre) {
  init_torque_on();
  bus.set_poll_period_us(1);
  const float q[4] = {90, 90, 90, 90};
  ASSERT_EQ(bus.move(q, 2000, us()), HxError::Ok);
  run(0.8);
  ASSERT_EQ(bus.stop(us()), HxError::Ok);
  run(0.02);
  double held[4];
  for (int i = 0; i < 4; ++i) {
    hxmodel::Servo* s = model.servo(i + 1);
    EXPECT_FALSE(s->moving());
    held[i] = s->exact_position_count();
    EXPECT_GT(held[i], 530);
    EXPECT_LT(held[i], count_of(90));
  }
  run(1.5);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(model.servo(i + 1)->exact_position_count(), held[i]);
  EXPECT_EQ(count_frames(kBroadcastId, 0x06), 2u);
  EXPECT_FALSE(bus.faulted());
}

// The driver writes the S_JOG itself (not through build_s_jog): the stop's frame is the
// codec's, byte for byte (the move's is checked in SynchronisedMoveIsOneBroadcastSJog).
TEST_F(BusFixture, StopFrameIsTheCodecsSJog) {
  init_torque_on();
  bus.set_poll_period_us(1);
  const float q[4] = {40, -40, 40, -40};
  ASSERT_EQ(bus.move(q, 2000, us()), HxError::Ok);
  run(0.5);
  ASSERT_EQ(bus.stop(us()), HxError::Ok);
  JogTag tags[4];
  for (int i = 0; i < 4; ++i) tags[i] = JogTag{bus.servo((uint8_t)i).count, kSetStop, (uint8_t)(i + 1), 0};
  uint8_t expect[32];
  BuildResult r = build_s_jog(expect, sizeof expect, kBroadcastId, 0, tags, 4);
  run(0.005);
  ASSERT_EQ(count_frames(kBroadcastId, 0x06), 2u);
  const auto& last = link.frames.back();
  bool found = false;
  for (const auto& f : link.frames)
    if (f.size() > 4 && f[4] == 0x06) found = to_hex(f) == to_hex(expect, r.size) || found;
  EXPECT_TRUE(found) << to_hex(last);
}

TEST_F(BusFixture, StopStillHoldsNearWhenTheFlagIsIgnored) {
  for (int id = 1; id <= 4; ++id) model.servo(id)->options().stop_flag_holds = false;  // [INF]
  init_torque_on();
  bus.set_poll_period_us(1);
  const float q[4] = {90, 90, 90, 90};
  ASSERT_EQ(bus.move(q, 2000, us()), HxError::Ok);
  run(0.8);
  ASSERT_EQ(bus.stop(us()), HxError::Ok);  // the tags carry the last measured positions
  const double at_stop = model.servo(1)->exact_position_count();
  run(0.5);
  EXPECT_FALSE(model.servo(1)->moving());
  EXPECT_NEAR(model.servo(1)->exact_position_count(), at_stop, 10.0);  // within a poll round
}

TEST_F(BusFixture, JogWaitsForThePollInFlightThenGoesOut) {
  init_torque_on();
  bus.set_poll_period_us(1);
  run(0.0031);  // mid-transaction, most likely
  const size_t before = link.frames.size();
  const double t_cmd = t;
  const float q[4] = {10, 10, 10, 10};
  ASSERT_EQ(bus.move(q, 500, us()), HxError::Ok);
  ASSERT_TRUE(run_until([&] { return count_frames(kBroadcastId, 0x06) == 1; }, 0.01));
  EXPECT_LT(t - t_cmd, 0.0045);  // at most one poll transaction (~2.6 ms) plus the jog's wire time
  EXPECT_GE(link.frames.size(), before + 1);
}

// The bus is full duplex: a jog does not wait for the reply of a status poll (nor for its
// timeout), and the poll's reply is still taken afterwards.
TEST_F(BusFixture, JogPreemptsTheAwaitedPollReply) {
  init_torque_on();
  bus.set_poll_period_us(1);
  run(0.01);
  const size_t polls = count_frames(2, 0x04);
  ASSERT_TRUE(run_until([&] { return count_frames(2, 0x04) > polls; }, 0.05));  // request out
  const uint32_t replies = bus.stats().replies;
  const double t_cmd = t;
  const float q[4] = {10, -10, 10, -10};
  ASSERT_EQ(bus.move(q, 500, us()), HxError::Ok);
  ASSERT_TRUE(run_until([&] { return count_frames(kBroadcastId, 0x06) == 1; }, 0.01));
  // The jog's 24 bytes take 2.04 ms on the wire; waiting for the 19-byte reply would add ~1.8 ms.
  EXPECT_LT(t - t_cmd, 0.0023);
  EXPECT_EQ(bus.stats().replies, replies + 1);  // the reply arrived while the jog went out
  run(0.05);
  EXPECT_EQ(bus.stats().timeouts, 0u);
  EXPECT_FALSE(bus.faulted());
}

// move_rad (the kernel's path) sends the counts move() sends for the same angles, with a
// calibration that has a direction and a zero offset, and refuses the same things.
TEST_F(BusFixture, MoveInRadiansSendsTheSameCounts) {
  cal[1] = JointCal{2, -1, 12.5f, 21, 1002};
  cal[2] = JointCal{3, 1, -7.25f, 21, 1002};
  ASSERT_EQ(bus.begin(&link, cal, 4, default_bus_config()), HxError::Ok);
  init_torque_on();
  const float sets[][4] = {{10, -20, 30, -40}, {0, 0, 0, 0}, {-89.5f, 45.2f, -3.3f, 77.7f},
                           {12.34f, -56.78f, 1.01f, -0.2f}};
  for (const auto& deg : sets) {
    float rad[4];
    for (int j = 0; j < 4; ++j) rad[j] = deg[j] * 0.0174532925f;
    ASSERT_EQ(bus.move(deg, 200, us()), HxError::Ok);
    run(0.01);
    ASSERT_EQ(bus.move_rad(rad, 200, us()), HxError::Ok);
    run(0.01);
    std::vector<std::vector<uint8_t>> jogs;
    for (const auto& f : link.frames)
      if (f[4] == 0x06) jogs.push_back(f);
    ASSERT_GE(jogs.size(), 2u);
    const auto& a = jogs[jogs.size() - 2];
    const auto& b = jogs[jogs.size() - 1];
    EXPECT_EQ(a, b) << deg[0] << " " << deg[1] << " " << deg[2] << " " << deg[3];
  }
  const float out_of_range[4] = {0, 0, 3.0f, 0};  // 172 deg
  EXPECT_EQ(bus.move_rad(out_of_range, 200, us()), HxError::OutOfRange);
  const float nan_angle[4] = {0, NAN, 0, 0};
  EXPECT_EQ(bus.move_rad(nan_angle, 200, us()), HxError::BadArgument);
  const float fine[4] = {0, 0, 0, 0};
  EXPECT_EQ(bus.move_rad(fine, -1, us()), HxError::BadArgument);
}

TEST_F(BusFixture, DriverClockWrapDoesNotTimeOut) {
  t0_us = 0xFFFFFFFFu - 150000u;  // the 32-bit microsecond clock wraps 0.15 s in
  init_torque_on();
  bus.set_poll_period_us(1);
  const float q[4] = {5, -5, 5, -5};
  ASSERT_EQ(bus.move(q, 300, us()), HxError::Ok);
  run(0.5);
  EXPECT_EQ(bus.stats().timeouts, 0u);
  EXPECT_FALSE(bus.faulted());
  EXPECT_TRUE(bus.all_in_position());
}

TEST_F(BusFixture, RegisterReadAndWrite) {
  ASSERT_EQ(bus.start_init(us()), HxError::Ok);
  wait_idle();
  ASSERT_EQ(bus.read_register(2, Memory::Eep, eep::kModelNo1, 4, us()), HxError::Ok);
  wait_idle();
  ASSERT_EQ(bus.result(), HxError::Ok);
  EXPECT_EQ(to_hex(bus.read_bytes(), 4), "01 01 00 90");  // DRS-0101, firmware 0.90
  const uint8_t blue = 0x02;
  ASSERT_EQ(bus.write_register(1, Memory::Ram, ram::kLedControl, &blue, 1, us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::Ok);
  EXPECT_EQ(model.servo(2)->ram(ram::kLedControl), 0x02);
  EXPECT_EQ(bus.read_register(0, Memory::Ram, 70, 8, us()), HxError::BadArgument);  // 70+8 > 74
  EXPECT_EQ(bus.read_register(0, Memory::Ram, 0, 9, us()), HxError::BadArgument);   // > 8 bytes
  EXPECT_EQ(bus.read_register(4, Memory::Ram, 0, 1, us()), HxError::BadArgument);   // no joint 4
  model.servo(1)->set_disconnected(true);
  ASSERT_EQ(bus.read_register(0, Memory::Ram, ram::kVoltage, 1, us()), HxError::Ok);
  EXPECT_EQ(bus.read_register(0, Memory::Ram, ram::kVoltage, 1, us()), HxError::Busy);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::NoReply);
}

TEST(BusStatic, ConversionsAndNames) {
  EXPECT_EQ(Bus::ms_to_ticks(672.0f), 60);
  EXPECT_EQ(Bus::ms_to_ticks(0.0f), 0);
  EXPECT_EQ(Bus::ms_to_ticks(5000.0f), 254);
  // The compares are made on the bits: the float answers at the edges.
  EXPECT_EQ(Bus::ms_to_ticks(-0.0f), 0);
  EXPECT_EQ(Bus::ms_to_ticks(-5.0f), 0);
  EXPECT_EQ(Bus::ms_to_ticks(NAN), 0);
  EXPECT_EQ(Bus::ms_to_ticks(INFINITY), 254);
  EXPECT_EQ(Bus::ms_to_ticks(1e-30f), 0);
  EXPECT_EQ(Bus::ms_to_ticks(2839.2f), 254);  // 253.5 + 0.5
  EXPECT_EQ(Bus::ms_to_ticks(2827.0f), 252);
  EXPECT_NEAR(Bus::min_duration_ms(60.0f), 166.0f, 0.01f);
  EXPECT_STREQ(error_name(HxError::Overload), "overload");
  EXPECT_EQ(fault_from_status(kErrInvalidPacket), HxError::Ok);
  EXPECT_EQ(fault_from_status(kErrOverload | kErrTemperature), HxError::Overload);
  hxmodel::BusModel m;
  SimLink l(m);
  Bus b;
  JointCal bad[2] = {{1, 1, 0, 21, 1002}, {1, 1, 0, 21, 1002}};
  EXPECT_EQ(b.begin(&l, bad, 2, default_bus_config()), HxError::BadArgument);  // same ID twice
  bad[1] = JointCal{2, 0, 0, 21, 1002};
  EXPECT_EQ(b.begin(&l, bad, 2, default_bus_config()), HxError::BadArgument);  // direction 0
  EXPECT_EQ(b.begin(&l, bad, 5, default_bus_config()), HxError::BadArgument);
}

}  // namespace
