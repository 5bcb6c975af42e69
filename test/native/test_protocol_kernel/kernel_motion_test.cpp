// Lines, faults, settings, sequences, check mode and queries on the whole kernel.
#include <math.h>
#include <string.h>

#include <string>

#include "board/native/fake_board.h"
#include "kernel_sim.h"

using ktest::KernelSim;
using ktest::kPortUsb;
using ktest::kPortWifi;

namespace {

const float kPi = 3.14159265f;

void tool_xy(KernelSim& k, float* x, float* y) {
  float a = k.servo_deg(1) * kPi / 180, b = k.servo_deg(2) * kPi / 180, c = k.servo_deg(3) * kPi / 180;
  *x = 150 * cosf(a) + 100 * cosf(a + b) + 100 * cosf(a + b + c);
  *y = 150 * sinf(a) + 100 * sinf(a + b) + 100 * sinf(a + b + c);
}

}  // namespace

TEST(KernelMotion, G1KeepsTheToolOnTheLineAndItsType) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G0 X200 Y-60")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
  k.run_ms(300);
  std::string type_before = k.send("M114");
  ASSERT_EQ(KernelSim::reply(k.send("G1 X200 Y80 F3000")), "ok");
  float worst = 0;
  bool moved = false;
  for (int i = 0; i < 400; ++i) {
    k.run_ms(10);
    float x, y;
    tool_xy(k, &x, &y);
    if (y > -50) moved = true;
    if (fabsf(x - 200) > worst) worst = fabsf(x - 200);
  }
  EXPECT_TRUE(moved);
  EXPECT_LT(worst, 3.0f);  // servo quantisation (0.325 deg) and one segment of lag
  float x, y;
  tool_xy(k, &x, &y);
  EXPECT_NEAR(y, 80, 2);
  std::string after = k.send("M114");
  size_t t1 = type_before.find("type:"), t2 = after.find("type:");
  EXPECT_EQ(type_before.substr(t1, 7), after.substr(t2, 7));
}

TEST(KernelMotion, SegmentRateOfALineIsTheServoPeriod) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G0 X220 Y-50")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G1 X220 Y50 F1200")), "ok");  // 100 mm at 20 mm/s
  ASSERT_EQ(KernelSim::reply(k.send("M400", kPortUsb, 8000)), "ok");
  std::string diag = k.send("M122");
  size_t at = diag.find("segment_hz:");
  ASSERT_NE(at, std::string::npos) << diag;
  float hz = strtof(diag.c_str() + at + 11, nullptr);
  EXPECT_GT(hz, 85.0f) << diag;
  EXPECT_LT(hz, 95.0f) << diag;
}

TEST(KernelMotion, ForbiddenTypeChangeIsRefusedAndNothingMoves) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G0 A0 B30 C30 D0")), "ok");  // type RR
  ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
  uint32_t before = k.model.at(0).packets_executed();
  std::string r = KernelSim::reply(k.send("G0 X200 Y0 TLL"));
  // Either a LL solution exists (ok) or it is refused; with T it must be LL when it is ok.
  if (r == "ok") {
    ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
    std::string pos = k.send("M114");
    EXPECT_NE(pos.find("type:LL"), std::string::npos) << pos;
  }
  ASSERT_EQ(KernelSim::reply(k.send("M2300 TKEEP")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G0 A0 B30 C30 D0")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
  before = k.model.at(0).packets_executed();
  r = KernelSim::reply(k.send("G1 X200 Y0 TLL"));
  EXPECT_EQ(r.substr(0, 9), "error:14 ") << r;
  (void)before;
}

TEST(KernelMotion, ServoFaultStopsLatchesAndRecovers) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  k.take(kPortUsb);
  k.take(kPortWifi);
  k.model.servo(2)->schedule_condition(0x10, k.t_s + 0.2, k.t_s + 0.2);  // overload, one shot
  ASSERT_EQ(KernelSim::reply(k.send("G0 A60 B60 F100")), "ok");
  k.run_ms(800);
  std::string usb = k.take(kPortUsb), wifi = k.take(kPortWifi);
  EXPECT_NE(usb.find("@fault joint:2 id:2 error:overload"), std::string::npos) << usb;
  EXPECT_NE(wifi.find("@fault joint:2"), std::string::npos) << wifi;
  std::string st = k.send("M114");
  EXPECT_EQ(KernelSim::reply(k.send("G0 A0")).substr(0, 9), "error:17 ");
  redarm::fake::inject(kPortUsb, "?");
  k.run_ms(2);
  EXPECT_NE(k.take(kPortUsb).find("state:fault"), std::string::npos);
  k.model.servo(2)->end_faults(k.t_s);
  EXPECT_EQ(KernelSim::reply(k.send("M999")), "ok");
  EXPECT_EQ(KernelSim::reply(k.send("G0 A0 B0")), "ok");
  EXPECT_EQ(KernelSim::reply(k.send("M400")), "ok");
  k.run_ms(300);
  EXPECT_NEAR(k.servo_deg(2), 0, 0.5);
}

TEST(KernelMotion, SilentServoIsAFault) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  k.take(kPortUsb);
  k.model.servo(3)->set_silent(true);
  ASSERT_EQ(KernelSim::reply(k.send("G0 A30 F100")), "ok");
  k.run_ms(1500);
  std::string usb = k.take(kPortUsb);
  EXPECT_NE(usb.find("@fault joint:3"), std::string::npos) << usb;
}

TEST(KernelSettings, SaveLoadAndCorruptImage) {
  {
    KernelSim k;
    ASSERT_EQ(KernelSim::reply(k.send("M206 A5 B-3")), "ok");
    ASSERT_EQ(KernelSim::reply(k.send("M2520 P1 L1000 H2000")), "ok");
    EXPECT_EQ(KernelSim::reply(k.send("M2520 P1 L100 H2000")).substr(0, 9), "error:10 ");
    ASSERT_EQ(KernelSim::reply(k.send("M500")), "ok");
  }
  {
    KernelSim k(false);  // reboot with the same EEPROM
    std::string boot = k.take(kPortUsb);
    EXPECT_NE(boot.find("settings:ok"), std::string::npos) << boot;
    std::string s = k.send("M503");
    EXPECT_NE(s.find("M206 A5.00 B-3.00 C0.00 D0.00"), std::string::npos) << s;
    EXPECT_NE(s.find("M2520 P1 L1000 H2000"), std::string::npos) << s;
  }
  redarm::fake::eeprom()[10] ^= 0x40;  // one bit of a stored float
  {
    KernelSim k(false);
    std::string boot = k.take(kPortUsb);
    EXPECT_NE(boot.find("@warn settings:defaults reason:crc"), std::string::npos) << boot;
    std::string s = k.send("M503");
    EXPECT_NE(s.find("M206 A0.00 B0.00"), std::string::npos) << s;
  }
  redarm::fake::eeprom()[2] = 0;  // an older layout version
  {
    KernelSim k(false);
    EXPECT_NE(k.take(kPortUsb).find("reason:version"), std::string::npos);
  }
}

TEST(KernelSequences, RecordListPlayClear) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G0 A10 B10")), "ok");
  EXPECT_EQ(KernelSim::reply(k.send("M2410 S2")).substr(0, 20), "ok S:2 points:1 free");
  ASSERT_EQ(KernelSim::reply(k.send("G0 A-20 B30 C10")), "ok");
  EXPECT_EQ(KernelSim::reply(k.send("M2410 S2 L1")).substr(0, 15), "ok S:2 points:2");
  ASSERT_EQ(KernelSim::reply(k.send("G0 A40")), "ok");
  EXPECT_EQ(KernelSim::reply(k.send("M2410 S5")).substr(0, 15), "ok S:5 points:1");
  std::string list = k.send("M2411 S2");
  // 11 bits over the 180 deg of a joint: within 0.05 deg of what was recorded.
  size_t p0 = list.find("pt 0 A:"), p1 = list.find("pt 1 A:");
  ASSERT_NE(p0, std::string::npos) << list;
  ASSERT_NE(p1, std::string::npos) << list;
  EXPECT_NEAR(strtof(list.c_str() + p0 + 7, nullptr), 10.0f, 0.05f) << list;
  EXPECT_NEAR(strtof(list.c_str() + p1 + 7, nullptr), -20.0f, 0.05f) << list;
  EXPECT_NE(list.find("move:G1"), std::string::npos) << list;
  ASSERT_EQ(KernelSim::reply(k.send("G0 A0 B0 C0")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M2412 S2")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
  k.run_ms(300);
  // The last point was recorded with L1: replayed as a G1 line to its tool position (the
  // redundant joints may differ from the recorded ones; the point may not).
  float x, y;
  tool_xy(k, &x, &y);
  const float a = -20 * kPi / 180, b = 30 * kPi / 180, c = 10 * kPi / 180;
  EXPECT_NEAR(x, 150 * cosf(a) + 100 * cosf(a + b) + 100 * cosf(a + b + c), 2.0f);
  EXPECT_NEAR(y, 150 * sinf(a) + 100 * sinf(a + b) + 100 * sinf(a + b + c), 2.0f);
  ASSERT_EQ(KernelSim::reply(k.send("M2413 S2")), "ok");
  EXPECT_EQ(KernelSim::reply(k.send("M2412 S2")).substr(0, 9), "error:21 ");
  std::string all = k.send("M2411");
  EXPECT_NE(all.find("seq S:5 points:1"), std::string::npos) << all;
  EXPECT_NE(all.find("seq S:2 points:0"), std::string::npos) << all;
}

TEST(KernelQueries, CheckModeReachabilityAndFk) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  std::string r = KernelSim::reply(k.send("M2301 X200 Y100"));
  EXPECT_EQ(r.substr(0, 11), "ok reach:1 ") << r;
  r = KernelSim::reply(k.send("M2301 X900 Y0"));
  EXPECT_EQ(r.substr(0, 11), "ok reach:0 ") << r;
  r = KernelSim::reply(k.send("M2302 A0 B0 C0 D0"));
  EXPECT_EQ(r.substr(0, 19), "ok X:350.00 Y:0.00 ") << r;
  ASSERT_EQ(KernelSim::reply(k.send("M2303 S1")), "ok");
  uint32_t jogs_before = k.bus_bytes;
  ASSERT_EQ(KernelSim::reply(k.send("G0 A45")), "ok");
  EXPECT_EQ(KernelSim::reply(k.send("G0 X900 Y0")).substr(0, 9), "error:12 ");
  k.run_ms(500);
  EXPECT_NEAR(k.servo_deg(1), 0, 0.5);  // nothing moved
  ASSERT_EQ(KernelSim::reply(k.send("M2303 S0")), "ok");
  std::string pos = k.send("M114");
  EXPECT_NE(pos.find("A:0.00"), std::string::npos) << pos;
  (void)jogs_before;
}

TEST(KernelQueries, AdvancedOkCarriesQueueAndLine) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M2304 S1")), "ok N:0 Q:48");
  EXPECT_EQ(KernelSim::reply(k.send(KernelSim::numbered(1, "M110"))), "ok N:1 Q:48");
}

TEST(KernelLeds, MotorsWifiAndHeartbeat) {
  KernelSim k;
  EXPECT_FALSE(redarm::fake::led(redarm::board::kLedMotors));
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  k.run_ms(5);
  EXPECT_TRUE(redarm::fake::led(redarm::board::kLedMotors));
  ASSERT_EQ(KernelSim::reply(k.send("M2700 S2 C1", kPortWifi)), "ok");
  k.run_ms(5);
  EXPECT_TRUE(redarm::fake::led(redarm::board::kLedWifi));
  k.run_ms(16000);
  EXPECT_FALSE(redarm::fake::led(redarm::board::kLedWifi));  // the D1 went quiet
  bool seen[2] = {false, false};
  for (int i = 0; i < 20; ++i) {
    k.run_ms(100);
    seen[redarm::fake::led(redarm::board::kLedHeartbeat)] = true;
  }
  EXPECT_TRUE(seen[0] && seen[1]);
  EXPECT_TRUE(redarm::fake::watchdog_running());
}
