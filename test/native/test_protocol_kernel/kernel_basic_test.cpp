// The kernel end to end on the native board: banner, replies, routing, errors, motion.
#include <math.h>

#include "kernel_sim.h"

using ktest::KernelSim;
using ktest::kPortUsb;
using ktest::kPortWifi;

TEST(Kernel, BootBannerOnBothPortsAndWarningForBlankEeprom) {
  KernelSim k;
  std::string usb = k.take(kPortUsb), wifi = k.take(kPortWifi);
  EXPECT_NE(usb.find("@boot FIRMWARE_NAME:redarm"), std::string::npos) << usb;
  EXPECT_NE(wifi.find("@boot FIRMWARE_NAME:redarm"), std::string::npos) << wifi;
  EXPECT_NE(usb.find("@warn settings:defaults reason:blank"), std::string::npos) << usb;
}

// The token after key up to the next space or line end ("" when absent).
std::string token(const std::string& text, const std::string& key) {
  size_t at = text.find(" " + key);
  if (at == std::string::npos) return "";
  at += key.size() + 1;
  return text.substr(at, text.find_first_of(" \n", at) - at);
}

TEST(Kernel, M115FirstLineAndOneOk) {
  KernelSim k;
  std::string boot = k.take(kPortUsb);
  std::string out = k.send("M115");
  EXPECT_EQ(out.compare(0, 21, "FIRMWARE_NAME:redarm "), 0) << out;
  EXPECT_EQ(KernelSim::reply(out), "ok");
  // @boot names its fields as M115 does (it said PROTOCOL: where M115 says PROTOCOL_VERSION:).
  for (const char* key : {"FIRMWARE_VERSION:", "PROTOCOL_VERSION:"}) {
    EXPECT_NE(token(boot, key), "") << key << boot;
    EXPECT_EQ(token(boot, key), token(out, key)) << key;
  }
}

TEST(Kernel, EveryLineGetsExactlyOneReply) {
  KernelSim k;
  k.take(kPortUsb);
  const char* lines[] = {"M115", "", "; comment", "G99", "X1", "G0 X1 A2", "M114", "G0 Q1",
                         "M2300 TZZ", "M110 N5", "M220 S500", "M400"};
  for (const char* l : lines) {
    std::string out = k.send(l);
    int finals = 0;
    size_t start = 0;
    while (start < out.size()) {
      size_t end = out.find('\n', start);
      std::string line = out.substr(start, end - start);
      if (line.compare(0, 2, "ok") == 0 || line.compare(0, 6, "error:") == 0) ++finals;
      start = end + 1;
    }
    k.run_ms(5);
    EXPECT_EQ(finals, 1) << "line '" << l << "' got:\n" << out;
    EXPECT_EQ(k.take(kPortUsb), "") << l;
  }
}

TEST(Kernel, ErrorCodes) {
  KernelSim k;
  EXPECT_EQ(KernelSim::reply(k.send("G99")).substr(0, 8), "error:1 ");
  EXPECT_EQ(KernelSim::reply(k.send("G0 A10")).substr(0, 9), "error:18 ");  // motors off
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  EXPECT_EQ(KernelSim::reply(k.send("G0 X200 A10")).substr(0, 9), "error:11 ");
  EXPECT_EQ(KernelSim::reply(k.send("G0 A100")).substr(0, 9), "error:13 ");
  EXPECT_EQ(KernelSim::reply(k.send("M220 S0")).substr(0, 9), "error:10 ");
  EXPECT_EQ(KernelSim::reply(k.send("M115 X1")).substr(0, 8), "error:9 ");
  EXPECT_EQ(KernelSim::reply(k.send("M280 P0.5 S1")).substr(0, 9), "error:10 ");
}

TEST(Kernel, RepliesGoToTheSendingPort) {
  KernelSim k;
  k.take(kPortUsb);
  k.take(kPortWifi);
  std::string w = k.send("M114", kPortWifi);
  EXPECT_EQ(KernelSim::reply(w), "ok");
  EXPECT_EQ(k.take(kPortUsb), "");
}

TEST(Kernel, JointMoveReachesTheServos) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G0 A10 B20 C-30 D5")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
  k.run_ms(300);
  EXPECT_NEAR(k.servo_deg(1), 10, 0.5);
  EXPECT_NEAR(k.servo_deg(2), 20, 0.5);
  EXPECT_NEAR(k.servo_deg(3), -30, 0.5);
  EXPECT_NEAR(k.servo_deg(4), 5, 0.5);
}

TEST(Kernel, CartesianMoveAndUnreachableTarget) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G0 X200 Y100")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
  k.run_ms(300);
  const float kPi = 3.14159265f;
  float a = k.servo_deg(1) * kPi / 180, b = k.servo_deg(2) * kPi / 180, c = k.servo_deg(3) * kPi / 180;
  float x = 150 * cosf(a) + 100 * cosf(a + b) + 100 * cosf(a + b + c);
  float y = 150 * sinf(a) + 100 * sinf(a + b) + 100 * sinf(a + b + c);
  EXPECT_NEAR(x, 200, 3);
  EXPECT_NEAR(y, 100, 3);
  uint32_t before = k.bus_bytes;
  std::string out = k.send("G0 X1000 Y0");
  EXPECT_EQ(KernelSim::reply(out).substr(0, 9), "error:12 ") << out;
  k.run_ms(50);
  std::string pos = k.send("M114");
  EXPECT_NE(pos.find("X:200.0"), std::string::npos) << pos;
  (void)before;
}
