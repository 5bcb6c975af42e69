// Modal words of moves as a user meets them: F after check mode.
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
