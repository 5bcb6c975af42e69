// The integer stand-ins for float compares on the G0 path (common/float_bits.h) and the
// byte-wise Words::has answer exactly as the float compares and the 32-bit mask do.
#include <gtest/gtest.h>

#include <math.h>

#include <vector>

#include "common/float_bits.h"
#include "protocol/gcode.h"

using redarm::float_bits;
using redarm::float_of_order;
using redarm::float_order;
using redarm::nonneg_greater;

namespace {

std::vector<float> samples() {
  std::vector<float> v = {0.0f, -0.0f, 1e-45f, -1e-45f, 1e-38f, -1e-38f, 0.01f, -0.01f, 0.5f,
                          -0.5f, 1.0f, -1.0f, 2.618f, -2.618f, 3.14159265f, -3.14159265f,
                          1e30f, -1e30f, INFINITY, -INFINITY, NAN, -NAN};
  for (float x = -4.0f; x <= 4.0f; x += 0.37f) v.push_back(x);
  return v;
}

TEST(FloatBits, OrderKeyRangeTestIsTheFloatRangeTest) {
  const std::vector<float> v = samples();
  for (float lo : v)
    for (float hi : v)
      for (float x : v) {
        if (isnan(lo) || isnan(hi)) continue;  // limits are numbers
        const bool want = x >= lo && x <= hi;
        const bool got = !(float_order(x) < float_order(lo) || float_order(x) > float_order(hi));
        ASSERT_EQ(want, got) << x << " in [" << lo << ", " << hi << "]";
      }
}

TEST(FloatBits, OrderKeysOfNumbersSortAsTheNumbers) {
  const std::vector<float> v = samples();
  for (float a : v)
    for (float b : v) {
      if (isnan(a) || isnan(b)) continue;
      ASSERT_EQ(a < b, float_order(a) < float_order(b)) << a << " " << b;
      ASSERT_EQ(a == b, float_order(a) == float_order(b)) << a << " " << b;
    }
}

TEST(FloatBits, FloatOfOrderUndoesTheKey) {
  for (float x : samples()) {
    if (isnan(x)) continue;
    const float back = float_of_order(float_order(x));
    ASSERT_EQ(float_bits(back), float_bits(x == 0.0f ? 0.0f : x)) << x;  // -0 comes back +0
  }
  EXPECT_EQ(float_of_order(redarm::kOrderInf), INFINITY);
  EXPECT_EQ(float_of_order(-redarm::kOrderInf), -INFINITY);
}

TEST(FloatBits, NonNegativeGreaterIsTheFloatGreater) {
  const std::vector<float> v = samples();
  for (float a : v)
    for (float b : v) {
      const float x = fabsf(a), y = fabsf(b);
      if (isnan(y)) continue;  // the running maximum is never NaN
      ASSERT_EQ(x > y, nonneg_greater(float_bits(x), float_bits(y))) << x << " " << y;
    }
}

TEST(Words, HasEveryLetterAsTheMask) {
  for (int set = 0; set < 26; ++set) {
    redarm::proto::Words w = {};
    w.present = (uint32_t)1 << set | (uint32_t)1 << ((set * 7 + 3) % 26);
    for (int l = 0; l < 26; ++l) {
      ASSERT_EQ((w.present >> l) & 1u, w.has((char)('A' + l)) ? 1u : 0u) << set << " " << l;
    }
  }
}

}  // namespace
