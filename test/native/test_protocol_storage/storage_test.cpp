// Settings image (version, CRC, range checks) and the sequence log (packing, capacity,
// clearing with compaction) over the native board's EEPROM.
#include <gtest/gtest.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "board/native/fake_board.h"
#include "settings/sequences.h"
#include "settings/settings.h"

using namespace redarm;

TEST(Settings, BlankThenSavedThenCorrupted) {
  fake::reset_all();
  settings::Settings s;
  EXPECT_EQ(settings::load(&s), settings::LoadResult::Blank);
  s.zero_deg[2] = 4.5f;
  s.servo_id[3] = 9;
  settings::save(&s);
  settings::Settings t;
  ASSERT_EQ(settings::load(&t), settings::LoadResult::Ok);
  EXPECT_FLOAT_EQ(t.zero_deg[2], 4.5f);
  EXPECT_EQ(t.servo_id[3], 9);
  // Every byte of the image up to its CRC (not the native build's tail padding).
  for (uint16_t byte = 4; byte < offsetof(settings::Settings, crc) + 2; ++byte) {
    fake::eeprom()[byte] ^= 0x01;
    settings::Settings u;
    EXPECT_NE(settings::load(&u), settings::LoadResult::Ok) << "byte " << byte;
    settings::Settings d;
    settings::defaults(&d);
    EXPECT_EQ(memcmp(&u.zero_deg, &d.zero_deg, sizeof(d.zero_deg)), 0) << "byte " << byte;  // defaults
    fake::eeprom()[byte] ^= 0x01;
  }
}

TEST(Settings, ValidCrcOverOutOfRangeValuesStillGivesDefaults) {
  fake::reset_all();
  settings::Settings s;
  settings::defaults(&s);
  s.servo_id[0] = 0;  // not a valid HerkuleX ID
  settings::save(&s);
  settings::Settings t;
  EXPECT_EQ(settings::load(&t), settings::LoadResult::Crc);
  EXPECT_EQ(t.servo_id[0], 1);
}

TEST(Sequences, PackingKeepsAPointWithinItsResolution) {
  seq::Point p = {{0.3f, -1.2f, 1.5f, -0.01f}, 42.0f, 63.0f, true};
  uint8_t raw[seq::kPointBytes];
  seq::encode(p, 6, raw);
  seq::Point q;
  uint8_t which;
  ASSERT_TRUE(seq::decode(raw, &which, &q));
  EXPECT_EQ(which, 6);
  EXPECT_TRUE(q.linear);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(q.joint_rad[j], p.joint_rad[j], 3.1416f / 2046);
  EXPECT_NEAR(q.z_mm, 42.0f, 60.0f / 255);
  EXPECT_NEAR(q.grip_pct, 63.0f, 100.0f / 127);
  seq::Point zero = {{0, 0, 0, 0}, 0, 0, false};
  seq::encode(zero, 0, raw);
  seq::decode(raw, &which, &q);
  EXPECT_FLOAT_EQ(q.joint_rad[0], 0.0f);  // the middle of a symmetric range is exact
}

TEST(Sequences, FillsTheStoreThenClearsAndCompacts) {
  fake::reset_all();
  seq::begin();
  EXPECT_FALSE(seq::header_was_valid());
  seq::Point p = {{0.1f, 0.2f, 0.3f, 0.4f}, 10, 50, false};
  uint16_t n = 0;
  while (seq::append(n % 3, p)) ++n;
  EXPECT_EQ(n, seq::kCapacity);
  EXPECT_GT(n, 480);  // the 4 KB EEPROM, less the settings: ~495 points of 8 bytes
  EXPECT_EQ(seq::count(1), (n + 1) / 3);
  seq::clear(1);
  EXPECT_EQ(seq::count(1), 0);
  EXPECT_EQ(seq::used(), n - (n + 1) / 3);
  EXPECT_TRUE(seq::append(1, p));
  seq::begin();  // as after a reset: the log survives
  EXPECT_TRUE(seq::header_was_valid());
  EXPECT_EQ(seq::count(1), 1);
  seq::clear(seq::kSequences);
  EXPECT_EQ(seq::used(), 0);
}
