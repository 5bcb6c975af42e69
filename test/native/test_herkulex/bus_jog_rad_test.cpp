// move_rad's range test on the angles' bits against the count test it replaces, and the
// header-first jog: the same bytes as the pending-jog path, one packet, nothing sent on error.
#include <gtest/gtest.h>
#include <math.h>
#include <string.h>

#include <random>
#include <vector>

#include "common/float_bits.h"
#include "hx_bus_fixture.h"

namespace hxtest {
namespace {

using redarm::float_of_order;
using redarm::float_order;

// The count test move_rad made before the header-first path (refresh_map's scale and
// offset, refresh_bounds' [min, max + 1] on the bits).
struct CountTest {
  float scale, offset;
  uint32_t lo_bits, hi_bits;
  CountTest(const JointCal& c, uint16_t min_count, uint16_t max_count) {
    scale = (float)c.direction * 57.2957795f * (1.0f / kDegPerCount);
    offset = c.zero_deg * (1.0f / kDegPerCount) + ((float)kCenterCount + 0.5f);
    const float lo = (float)min_count, hi = (float)max_count + 1.0f;
    memcpy(&lo_bits, &lo, 4);
    memcpy(&hi_bits, &hi, 4);
  }
  bool ok(float rad) const {
    const float f = rad * scale + offset;
    uint32_t b;
    memcpy(&b, &f, 4);
    return b >= lo_bits && b <= hi_bits;
  }
  // The last passing key below the first failing one above `from` (a passing key).
  int32_t edge(int32_t from, int dir) const {
    int32_t step = 1 << 20, k = from;
    while (step) {
      const int32_t n = k + dir * step;
      if (ok(float_of_order(n))) k = n;
      else step >>= 1;
    }
    return k;
  }
};

struct JogRad : BusFixture {
  // Angles at and next to each joint's edges, and random ones, one joint at a time (the
  // others at 0): move_rad accepts exactly what the count test accepts.
  void check_edges(int joint, const CountTest& ct, int* checked) {
    const int32_t k0 = float_order(0.0f);
    ASSERT_TRUE(ct.ok(0.0f));
    std::vector<float> angles;
    for (int dir : {-1, 1}) {
      const int32_t e = ct.edge(k0, dir);
      for (int32_t d = -300; d <= 300; ++d) angles.push_back(float_of_order(e + d));
    }
    std::mt19937 rng(7 + joint);
    std::uniform_real_distribution<float> wide(-4.0f, 4.0f);
    for (int i = 0; i < 2000; ++i) angles.push_back(wide(rng));
    angles.push_back(INFINITY);
    angles.push_back(-INFINITY);
    angles.push_back(-0.0f);
    for (float a : angles) {
      float rad[4] = {0, 0, 0, 0};
      rad[joint] = a;
      const HxError want = ct.ok(a) ? HxError::Ok : HxError::OutOfRange;
      ASSERT_EQ(bus.move_rad(rad, 200, us()), want) << "joint " << joint << " angle " << a;
      ++*checked;
      run(0.0025);  // the jog's wire time and gap: the next one goes out at once again
    }
  }
};

TEST_F(JogRad, RangeTestOnTheBitsAcceptsWhatTheCountTestAccepts) {
  cal[1] = JointCal{2, -1, 12.5f, 21, 1002};
  cal[2] = JointCal{3, 1, -7.25f, 100, 900};
  cal[3] = JointCal{4, -1, 33.3f, 300, 700};
  ASSERT_EQ(bus.begin(&link, cal, 4, default_bus_config()), HxError::Ok);
  init_torque_on();
  int checked = 0;
  for (int j = 0; j < 4; ++j) {
    // The model servos report 21..1002: the kernel's range is the narrower one.
    check_edges(j, CountTest(cal[j], cal[j].min_count, cal[j].max_count), &checked);
  }
  EXPECT_EQ(checked, 4 * (2 * 601 + 2003));
  float nan_angle[4] = {0, 0, NAN, 0};
  EXPECT_EQ(bus.move_rad(nan_angle, 200, us()), HxError::BadArgument);
  nan_angle[2] = -NAN;
  EXPECT_EQ(bus.move_rad(nan_angle, 200, us()), HxError::BadArgument);
}

// A jog sent header first (the bus free) and one left pending (a jog still on the wire)
// carry the same bytes, as one packet each; a refused one sends nothing.
TEST_F(JogRad, HeaderFirstJogHasThePendingJogsBytes) {
  init_torque_on();
  const float rad[4] = {0.3f, -0.7f, 1.1f, -0.05f};
  run(0.05);
  size_t before = link.frames.size();
  ASSERT_EQ(bus.move_rad(rad, 340, us()), HxError::Ok);  // the bus is free: header first
  ASSERT_EQ(bus.move_rad(rad, 340, us()), HxError::Ok);  // the first still on the wire: pending
  run(0.01);
  std::vector<std::vector<uint8_t>> jogs;
  for (size_t i = before; i < link.frames.size(); ++i)
    if (link.frames[i][4] == 0x06) jogs.push_back(link.frames[i]);
  ASSERT_EQ(jogs.size(), 2u);
  EXPECT_EQ(jogs[0], jogs[1]);
  EXPECT_EQ(jogs[0].size(), 24u);
  EXPECT_EQ(jogs[0][7], 30);  // 340 ms = 30.4 ticks
  before = link.frames.size();
  const float far[4] = {0, 0, 0, 3.2f};
  EXPECT_EQ(bus.move_rad(far, 340, us()), HxError::OutOfRange);
  run(0.01);
  EXPECT_EQ(link.frames.size(), before);
}

}  // namespace
}  // namespace hxtest
