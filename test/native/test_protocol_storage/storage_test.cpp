// Settings image (version, CRC, range checks) and the sequence log (packing, capacity,
// clearing with compaction) over the native board's EEPROM.
#include <gtest/gtest.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "board/native/fake_board.h"
#include "settings/seq_clear.h"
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
  // What M2510 and M2520 refuse: colliding IDs, a pulse mapping of one value.
  settings::defaults(&s);
  s.servo_id[0] = s.servo_id[1] = s.servo_id[2] = s.servo_id[3] = 1;
  settings::save(&s);
  EXPECT_EQ(settings::load(&t), settings::LoadResult::Crc);
  EXPECT_EQ(t.servo_id[3], 4);
  settings::defaults(&s);
  s.z_us_at_min = s.z_us_at_max = 1500;
  settings::save(&s);
  EXPECT_EQ(settings::load(&t), settings::LoadResult::Crc);
  EXPECT_NE(t.z_us_at_min, t.z_us_at_max);
}

TEST(Settings, OnlyAnErasedImageIsBlank) {
  fake::reset_all();
  settings::Settings t;
  EXPECT_EQ(settings::load(&t), settings::LoadResult::Blank);  // the chip's 0xFF
  memset(fake::eeprom(), 0, 64);  // zeros (or another program's bytes): damage
  EXPECT_EQ(settings::load(&t), settings::LoadResult::Crc);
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

// Clearing one sequence a step at a time: each step writes at most one EEPROM byte and none
// while a write is pending (so the kernel's loop never waits on the EEPROM), the other
// sequences keep their points in order, and a reset at any step leaves a readable log.
TEST(Sequences, ClearOfOneSequenceIsIncrementalAndKeepsTheOthersInOrder) {
  fake::reset_all();
  seq::begin();
  const uint16_t kPoints = 60;
  for (uint16_t i = 0; i < kPoints; ++i) {
    seq::Point p = {{0.01f * i, -0.01f * i, 0.0f, 0.0f}, 10, (float)(i % 100), i % 2 == 0};
    ASSERT_TRUE(seq::append(i % 3 == 1 ? 1 : 0, p));
  }
  const uint16_t keep = seq::count(0);
  ASSERT_TRUE(seq::clear_begin(1));
  EXPECT_FALSE(seq::clear_begin(2));  // one at a time
  fake::set_eeprom_ready(false);
  const uint32_t before = fake::eeprom_writes();
  for (int i = 0; i < 50; ++i) seq::clear_step();  // a write pending: nothing is written
  EXPECT_EQ(fake::eeprom_writes(), before);
  fake::set_eeprom_ready(true);
  uint32_t steps = 0, torn_header_steps = 0;
  for (;;) {
    const uint32_t w = fake::eeprom_writes();
    const bool done = seq::clear_step();
    ASSERT_LE(fake::eeprom_writes() - w, 1u) << "step " << steps;
    ++steps;
    // What a reset now would find: points of sequence 0 never lost, never out of order.
    uint8_t image[4096];
    memcpy(image, fake::eeprom(), sizeof(image));
    const uint16_t used_now = seq::used();
    seq::begin();
    if (!seq::header_was_valid()) {
      // Only while the new count and CRC are written (the header is not written atomically,
      // as on every append): the last few steps.
      ++torn_header_steps;
    } else {
      uint16_t cursor = 0, n = 0;
      seq::Point q;
      float last_a = -1.0f;
      while (seq::next(0, &cursor, &q)) {
        EXPECT_GE(q.joint_rad[0], last_a - 1e-6f) << "step " << steps;
        last_a = q.joint_rad[0];
        ++n;
      }
      EXPECT_GE(n, keep) << "step " << steps;
      EXPECT_LE(n, keep + 1) << "step " << steps;  // at most one point twice, mid-move
      EXPECT_TRUE(torn_header_steps == 0 || done) << "valid after torn, step " << steps;
    }
    memcpy(fake::eeprom(), image, sizeof(image));
    seq::set_used(used_now);
    if (done) break;
    ASSERT_LT(steps, 20000u);
  }
  EXPECT_FALSE(seq::clearing());
  EXPECT_LE(torn_header_steps, 4u);  // count and CRC bytes
  EXPECT_GT(steps, 100u);            // many small steps, not one long one
  EXPECT_EQ(fake::eeprom_writes_while_busy(), 0u);
  EXPECT_EQ(seq::count(1), 0);
  EXPECT_EQ(seq::count(0), keep);
  EXPECT_EQ(seq::used(), keep);
  seq::begin();
  EXPECT_TRUE(seq::header_was_valid());
  EXPECT_EQ(seq::count(0), keep);
  uint16_t cursor = 0, i = 0;
  seq::Point q;
  for (uint16_t k = 0; k < kPoints; ++k) {
    if (k % 3 == 1) continue;
    ASSERT_TRUE(seq::next(0, &cursor, &q));
    EXPECT_NEAR(q.joint_rad[0], 0.01f * k, 1e-3f) << "point " << i;
    EXPECT_EQ(q.linear, k % 2 == 0);
    ++i;
  }
}

// Counting reads the tag byte (sequence and deleted flag) of each entry: it must agree with
// decoding every point, and a header that is not ours says whether it was erased or damaged.
TEST(Sequences, TagCountsMatchDecodingAndTheHeaderSaysBlankOrCrc) {
  fake::reset_all();
  EXPECT_EQ(seq::begin(), settings::LoadResult::Blank);  // erased EEPROM
  EXPECT_EQ(seq::begin(), settings::LoadResult::Ok);     // its header was written then
  for (uint16_t i = 0; i < 100; ++i) {
    seq::Point p = {{0.01f * i, 0, 0, 0}, 10, 50, i % 2 == 1};
    ASSERT_TRUE(seq::append((uint8_t)(i * 7 % 8), p));
  }
  // A dropped entry (its deleted flag set, as a clear leaves it mid-way) counts for nobody.
  fake::eeprom()[seq::kPointsAddr + 5 * seq::kPointBytes + seq::kTagByte] |= seq::kDeletedMask;
  uint16_t all[seq::kSequences];
  seq::count_all(all);
  for (uint8_t s = 0; s < seq::kSequences; ++s) {
    uint16_t decoded = 0, cursor = 0;
    seq::Point q;
    while (seq::next(s, &cursor, &q)) ++decoded;
    EXPECT_EQ(seq::count(s), decoded) << "sequence " << (int)s;
    EXPECT_EQ(all[s], decoded) << "sequence " << (int)s;
  }
  EXPECT_EQ(all[5 * 7 % 8], 11);  // 12 appended (entries 5, 13 .. 93), one dropped
  fake::eeprom()[seq::kHeaderAddr] ^= 0xFF;  // a damaged magic is not a blank EEPROM
  fake::eeprom()[seq::kHeaderAddr + 1] ^= 0xFF;
  EXPECT_EQ(seq::begin(), settings::LoadResult::Crc);
  EXPECT_EQ(seq::used(), 0);
}
