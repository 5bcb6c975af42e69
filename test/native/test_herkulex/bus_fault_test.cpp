// The driver against the model: polling, fault detection and latching, retries, recovery.
#include <string>

#include "hx_bus_fixture.h"

using namespace hxtest;

namespace {

struct Faults : BusFixture {
  void SetUp() override {
    BusFixture::SetUp();
    init_torque_on();
    bus.set_poll_period_us(1);  // back to back, as during motion
  }
  void inject(const std::string& spec) {
    std::string err;
    ASSERT_TRUE(model.apply_fault(spec, t, &err)) << err;
  }
  const float q[4] = {20, -20, 30, -30};
};

TEST_F(Faults, PollingIsRoundRobinAndTracksTheMove) {
  ASSERT_EQ(bus.move(q, 600, us()), HxError::Ok);
  run(0.3);
  // Mid-move the polled positions follow the servos to within a poll period of motion.
  for (uint8_t j = 0; j < 4; ++j) {
    EXPECT_NEAR(bus.position_deg(j), model.servo(j + 1)->position_deg(), 1.5f) << (int)j;
    EXPECT_TRUE(bus.servo(j).status_detail & kDetMoving);
  }
  std::vector<uint8_t> order;
  for (const auto& f : link.frames)
    if (f[4] == 0x04 && f[7] == ram::kTorqueControl) order.push_back(f[3]);
  ASSERT_GT(order.size(), 40u);
  for (size_t i = 1; i < order.size(); ++i) EXPECT_EQ(order[i], order[i - 1] % 4 + 1);
  run(0.5);
  EXPECT_TRUE(bus.all_in_position());
  for (uint8_t j = 0; j < 4; ++j) EXPECT_NEAR(bus.position_deg(j), q[j], 0.17f);
  EXPECT_EQ(bus.stats().timeouts, 0u);
  EXPECT_EQ(bus.stats().bad_checksums, 0u);
}

TEST_F(Faults, OverloadIsDetectedLatchedAndRecovered) {
  ASSERT_EQ(bus.move(q, 1000, us()), HxError::Ok);
  run(0.2);
  const double t_fault = t;
  inject("overload:2");
  ASSERT_TRUE(run_until([&] { return bus.faulted(); }, 0.1));
  const double latency_s = t - t_fault;
  EXPECT_LT(latency_s, 0.012);  // within one round of 4 polls
  RecordProperty("overload_detect_ms", std::to_string(latency_s * 1000));
  Fault f;
  ASSERT_TRUE(bus.take_fault(&f));
  EXPECT_EQ(f.joint, 1);
  EXPECT_EQ(f.error, HxError::Overload);
  EXPECT_TRUE(f.status_error & kErrOverload);
  EXPECT_FALSE(bus.take_fault(&f));
  EXPECT_EQ(model.servo(2)->torque(), 0x00);  // the servo's torque policy let go
  EXPECT_EQ(bus.move(q, 500, us()), HxError::Faulted);
  EXPECT_EQ(bus.set_torque(Torque::On, us()), HxError::Faulted);
  // Recovery: clear, then torque on again (the servo never re-enables itself).
  ASSERT_EQ(bus.clear(us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::Ok);
  EXPECT_FALSE(bus.faulted());
  EXPECT_EQ(model.servo(2)->status_error(), 0);
  EXPECT_EQ(bus.move(q, 500, us()), HxError::TorqueOff);
  ASSERT_EQ(bus.set_torque(Torque::On, us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::Ok);
  EXPECT_EQ(bus.move(q, 500, us()), HxError::Ok);
  run(1.0);
  EXPECT_TRUE(bus.all_in_position());
  EXPECT_FALSE(bus.faulted());
}

TEST_F(Faults, PersistingOverTemperatureComesBackAfterAClear) {
  inject("overtemp:1");
  ASSERT_TRUE(run_until([&] { return bus.faulted(); }, 0.1));
  EXPECT_EQ(bus.servo(0).fault, HxError::OverTemperature);
  EXPECT_GT(bus.servo(0).temperature_raw, 0xDE);
  ASSERT_EQ(bus.clear(us()), HxError::Ok);
  wait_idle();
  // The servo re-raises it only after 504 ms, but its temperature reads above its limit now:
  // the clear says so at once (M999 answers an error, torque is not restored meanwhile).
  EXPECT_EQ(bus.result(), HxError::OverTemperature);
  EXPECT_TRUE(bus.faulted());
  EXPECT_EQ(bus.servo(0).fault, HxError::OverTemperature);
  Fault f;
  ASSERT_TRUE(bus.take_fault(&f));
  EXPECT_EQ(f.joint, 0);
  EXPECT_EQ(f.error, HxError::OverTemperature);
  run(1.0);
  EXPECT_EQ(bus.servo(0).fault, HxError::OverTemperature);
  inject("clear:1");  // it cools down
  ASSERT_EQ(bus.clear(us()), HxError::Ok);
  wait_idle();
  ASSERT_EQ(bus.set_torque(Torque::On, us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::Ok);
  run(1.0);
  EXPECT_FALSE(bus.faulted());
}

TEST_F(Faults, PersistingInputVoltageFailsTheClear) {
  inject("voltage:3");
  ASSERT_TRUE(run_until([&] { return bus.faulted(); }, 0.1));
  ASSERT_EQ(bus.clear(us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::InputVoltage);
  EXPECT_EQ(bus.servo(2).fault, HxError::InputVoltage);
  EXPECT_EQ(bus.servo(0).fault, HxError::Ok);
  inject("clear:3");
  ASSERT_EQ(bus.clear(us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::Ok);
  EXPECT_FALSE(bus.faulted());
}

TEST_F(Faults, TorqueOnReportsTheErrorThatHoldsTorqueOff) {
  bus.set_poll_period_us(0);
  ASSERT_EQ(bus.set_torque(Torque::Free, us()), HxError::Ok);
  wait_idle();
  model.servo(3)->set_ram(48, kErrInputVoltage);  // the driver has not seen it yet
  ASSERT_EQ(bus.set_torque(Torque::On, us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::InputVoltage);
  EXPECT_EQ(model.servo(3)->torque(), 0x00);
  EXPECT_EQ(bus.servo(2).fault, HxError::InputVoltage);
}

TEST_F(Faults, ADroppedReplyIsRetried) {
  int polls_to_3 = 0;
  link.on_frame = [&](const std::vector<uint8_t>& f) {
    if (f[3] == 3 && f[4] == 0x04) model.servo(3)->set_silent(++polls_to_3 == 1);
  };
  run(0.05);
  EXPECT_FALSE(bus.faulted());
  EXPECT_EQ(bus.stats().timeouts, 1u);
  EXPECT_EQ(bus.stats().retries, 1u);
  EXPECT_GT(polls_to_3, 2);
  EXPECT_GT(bus.servo(2).updated_us, us() - 20000);
}

TEST_F(Faults, ASilentServoIsReportedAfterTheRetries) {
  inject("silent:4");
  ASSERT_TRUE(run_until([&] { return bus.faulted(); }, 0.2));
  Fault f;
  ASSERT_TRUE(bus.take_fault(&f));
  EXPECT_EQ(f.id, 4);
  EXPECT_EQ(f.error, HxError::NoReply);
  EXPECT_EQ(bus.stats().timeouts, 3u);
  EXPECT_EQ(bus.move(q, 500, us()), HxError::Faulted);
  // Left out of the polling until clear(); the others go on being polled.
  const size_t to4 = count_frames(4, 0x04, ram::kTorqueControl);
  const size_t to1 = count_frames(1, 0x04, ram::kTorqueControl);
  run(0.1);
  EXPECT_EQ(count_frames(4, 0x04, ram::kTorqueControl), to4);
  EXPECT_GT(count_frames(1, 0x04, ram::kTorqueControl), to1 + 8);  // ~14 in 100 ms
  inject("silent:4:0");
  ASSERT_EQ(bus.clear(us()), HxError::Ok);
  wait_idle();
  EXPECT_EQ(bus.result(), HxError::Ok);
  run(0.05);
  EXPECT_GT(count_frames(4, 0x04, ram::kTorqueControl), to4);
  EXPECT_FALSE(bus.faulted());
}

TEST_F(Faults, CorruptedRepliesAreRetriedThenReported) {
  inject("corrupt:2:0.05");
  run(1.0);
  EXPECT_GT(bus.stats().bad_checksums, 0u);
  EXPECT_GE(bus.stats().retries, bus.stats().bad_checksums > 0 ? 1u : 0u);
  EXPECT_FALSE(bus.faulted()) << "a 5 % corruption rate must be absorbed by the retries";
  inject("corrupt:2:1");
  ASSERT_TRUE(run_until([&] { return bus.faulted(); }, 0.1));
  EXPECT_EQ(bus.servo(1).fault, HxError::BadChecksum);
}

TEST_F(Faults, PositionJunkAndGarbageSizeBytesAreSurvived) {
  inject("junk:1:0x6000");  // §6 #15a: bits 10..15 of the position word
  inject("badsize:2:0.1");  // §6 #15b: firmware 0.90's garbage size byte in read ACKs
  ASSERT_EQ(bus.move(q, 300, us()), HxError::Ok);
  run(1.0);
  EXPECT_FALSE(bus.faulted());
  EXPECT_GT(bus.stats().retries, 0u);
  EXPECT_NEAR(bus.position_deg(0), q[0], 0.17f);
  EXPECT_NEAR(bus.position_deg(1), q[1], 0.17f);
}

TEST_F(Faults, MalformedAcksAreRetriedThenReported) {
  // Servo 2 answers its polls with a read ACK whose Len disagrees with its size.
  bus.set_poll_period_us(0);
  run(0.01);
  inject("silent:2");
  link.on_frame = [&](const std::vector<uint8_t>& f) {
    if (f[3] != 2 || f[4] != 0x04) return;
    uint8_t ack[32];
    const uint8_t d[5] = {f[7], 9, 0, 0, 0x40};  // claims 9 register bytes, carries 1
    BuildResult r = build_packet(ack, sizeof ack, 2, 0x44, d, 5);
    link.inject_rx(std::vector<uint8_t>(ack, ack + r.size));
  };
  bus.set_poll_period_us(1);
  ASSERT_TRUE(run_until([&] { return bus.faulted(); }, 0.1));
  EXPECT_EQ(bus.servo(1).fault, HxError::BadReply);
  EXPECT_EQ(bus.stats().timeouts, 0u);  // each malformed ACK was retried at once
  EXPECT_EQ(bus.stats().retries, 2u);
}

TEST_F(Faults, InvalidPacketFlagIsClearedNotReported) {
  // A request to servo 2 corrupted on the way (checksum broken): the servo flags 0x08 / 0x04.
  link.inject_raw(hex("FF FF 0A 02 03 00 00 34 01 60"));
  ASSERT_TRUE(run_until([&] { return bus.stats().invalid_packet_flags > 0; }, 0.05));
  ASSERT_TRUE(run_until([&] { return model.servo(2)->status_error() == 0; }, 0.05));
  run(0.05);
  EXPECT_FALSE(bus.faulted());
  EXPECT_EQ(bus.servo(1).status_error, 0);
}

TEST_F(Faults, AShortPushIsToleratedALongOneIsAnOverload) {
  ASSERT_EQ(bus.move(q, 300, us()), HxError::Ok);
  run(0.5);
  inject("push:3:15@" + std::to_string(t) + "-" + std::to_string(t + 0.5));
  run(0.25);
  EXPECT_FALSE(bus.in_position(2));
  EXPECT_NEAR(bus.position_deg(2), q[2] + 15.0f, 0.5f);
  run(0.5);
  EXPECT_TRUE(bus.in_position(2));
  EXPECT_FALSE(bus.faulted());
  inject("push:3:-15");  // held off for good: overload after 1.68 s
  ASSERT_TRUE(run_until([&] { return bus.faulted(); }, 2.0));
  EXPECT_EQ(bus.servo(2).fault, HxError::Overload);
}

TEST_F(Faults, TorqueLostWithoutAnErrorIsAFault) {
  model.servo(1)->set_ram(52, 0x00);  // a brown-out reset, say
  ASSERT_TRUE(run_until([&] { return bus.faulted(); }, 0.05));
  EXPECT_EQ(bus.servo(0).fault, HxError::TorqueRefused);
}

}  // namespace
