// Modal words of moves as a user meets them: F after check mode, T alone, F on a Z-only G1.
#include <stdlib.h>

#include <string>

#include "kernel_sim.h"

using ktest::KernelSim;

namespace {

// Simulated seconds from a line's ok to the end of M400.
double seconds_of(KernelSim& k, const std::string& line) {
  EXPECT_EQ(KernelSim::reply(k.send(line)), "ok") << line;
  const double t0 = k.t_s;
  EXPECT_EQ(KernelSim::reply(k.send("M400", ktest::kPortUsb, 30000)), "ok");
  return k.t_s - t0;
}

std::string type_of(KernelSim& k) {
  std::string pos = k.send("M114");
  size_t at = pos.find("type:");
  return at == std::string::npos ? "?" : pos.substr(at + 5, 2);
}

float word_of(const std::string& text, const char* key) {
  size_t at = text.find(key);
  return at == std::string::npos ? -9999.0f : strtof(text.c_str() + at + strlen(key), nullptr);
}

}  // namespace

// A dry run's F is the dry run's: after M2303 S0 the modal F is the one from before. It
// leaked: a program checked with F60 made the next 10 mm G1 without F take 10 s, not 0.1 s.
TEST(KernelModal, CheckModeLeavesTheModalFeedAsItWas) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G0 X200 Y0")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G1 X210 Y0 F6000")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M2303 S1")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G1 X250 Y0 F60")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M2303 S0")), "ok");
  const double s = seconds_of(k, "G1 X200 Y0");  // 10 mm at F6000: 0.1 s
  EXPECT_LT(s, 0.5) << "the dry run's F60 was kept";
}

// "G0 TLL" is "G0 X<here> Y<here> TLL": words left out keep their value. It answered ok and
// did nothing (the type stayed RR), while the same line with X and Y changed the type.
TEST(KernelModal, TypeWordAloneReconfiguresAtThePresentPoint) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G0 X200 Y0 TRR")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
  ASSERT_EQ(type_of(k), "RR");
  const std::string before = k.send("M114");
  ASSERT_EQ(KernelSim::reply(k.send("G0 TLL")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
  const std::string after = k.send("M114");
  EXPECT_EQ(type_of(k), "LL") << after;
  EXPECT_NEAR(word_of(after, "X:"), word_of(before, "X:"), 0.05f) << after;
  EXPECT_NEAR(word_of(after, "Y:"), word_of(before, "Y:"), 0.05f) << after;
  // A line never changes type: refused, as with X and Y given.
  EXPECT_EQ(KernelSim::reply(k.send("G1 TRR")).substr(0, 8), "error:14");
  EXPECT_EQ(type_of(k), "LL");
}

// G1 Z alone moves the stage at F (mm/min) as G-code has it, within the M203 Z speed: it
// went at the Z speed whatever F said ("G1 Z20 F60" took 0.36 s, not 10 s).
TEST(KernelModal, ZOnlyLineMovesAtItsFeed) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("G0 X200 Y0 Z10")), "ok");
  ASSERT_EQ(KernelSim::reply(k.send("M400")), "ok");
  const double slow = seconds_of(k, "G1 Z15 F60");  // 5 mm at 1 mm/s
  EXPECT_NEAR(slow, 5.0, 0.2);
  const double fast = seconds_of(k, "G1 Z25 F600000");  // capped by M203 Z
  EXPECT_LT(fast, 1.0);
  const double rapid = seconds_of(k, "G0 Z15 F60");  // G0: the Z speed, F aside
  EXPECT_LT(rapid, 1.0);
}
