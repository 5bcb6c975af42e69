// The firmware codec against every byte example of the reference (§3.3), byte for byte.
#include <gtest/gtest.h>

#include "herkulex/hx_codec.h"
#include "hx_test_util.h"

using namespace redarm::herkulex;
using hxtest::to_hex;

namespace {

uint8_t buf[kMaxPacketSize + 8];

std::string hexof(BuildResult r) {
  EXPECT_EQ(r.error, CodecError::Ok);
  return to_hex(buf, r.size);
}

TEST(Codec, TorqueOn) {
  EXPECT_EQ(hexof(build_torque(buf, sizeof buf, 0xFD, Torque::On)),
            "FF FF 0A FD 03 A0 5E 34 01 60");
}

TEST(Codec, Stat) {
  EXPECT_EQ(hexof(build_stat(buf, sizeof buf, 0xFD)), "FF FF 07 FD 07 FC 02");
  EXPECT_EQ(hexof(build_stat(buf, sizeof buf, kBroadcastId)), "FF FF 07 FE 07 FE 00");
}

TEST(Codec, StatAck) {
  EXPECT_EQ(hexof(build_ack(buf, sizeof buf, 0xFD, Cmd::Stat, 0x00, 0x40)),
            "FF FF 09 FD 47 F2 0C 00 40");
}

TEST(Codec, Reboot) {
  EXPECT_EQ(hexof(build_reboot(buf, sizeof buf, 0xFD)), "FF FF 07 FD 09 F2 0C");
}

TEST(Codec, RamReadLedAndItsAck) {
  EXPECT_EQ(hexof(build_ram_read(buf, sizeof buf, 0xFD, ram::kLedControl, 1)),
            "FF FF 09 FD 04 C4 3A 35 01");
  const uint8_t led = 0x01;
  EXPECT_EQ(hexof(build_read_ack(buf, sizeof buf, 0xFD, Cmd::RamRead, ram::kLedControl, &led, 1,
                                 0x00, 0x42)),
            "FF FF 0C FD 44 C2 3C 35 01 01 00 42");
}

TEST(Codec, RamReadPositionAndItsAck) {
  EXPECT_EQ(hexof(build_ram_read(buf, sizeof buf, 0xFD, ram::kCalibratedPosition, 2)),
            "FF FF 09 FD 04 C8 36 3A 02");
  const uint8_t pos[2] = {0x1F, 0x62};
  EXPECT_EQ(hexof(build_read_ack(buf, sizeof buf, 0xFD, Cmd::RamRead, 0x3A, pos, 2, 0, 0x42)),
            "FF FF 0D FD 44 B2 4C 3A 02 1F 62 00 42");
}

TEST(Codec, LedGreen) {
  const uint8_t v = 0x01;
  EXPECT_EQ(hexof(build_ram_write(buf, sizeof buf, 0xFD, ram::kLedControl, &v, 1)),
            "FF FF 0A FD 03 C0 3E 35 01 01");
}

TEST(Codec, ClearStatus) {
  EXPECT_EQ(hexof(build_clear_status(buf, sizeof buf, 0xFD)), "FF FF 0B FD 03 C6 38 30 02 00 00");
  EXPECT_EQ(hexof(build_clear_status(buf, sizeof buf, kBroadcastId)),
            "FF FF 0B FE 03 C4 3A 30 02 00 00");
}

TEST(Codec, AckPolicy) {
  EXPECT_EQ(hexof(build_ack_policy(buf, sizeof buf, 0xFD, AckPolicy::All)),
            "FF FF 0A FD 03 F6 08 01 01 02");
}

TEST(Codec, SJogExamples) {
  JogTag t = {512, kSetLedGreen, 0xFD, 0};
  EXPECT_EQ(hexof(build_s_jog(buf, sizeof buf, 0xFD, 60, &t, 1)),
            "FF FF 0C FD 06 30 CE 3C 00 02 04 FD");
  JogTag turn = {0x02C0, kSetTurnMode | kSetLedBlue, 0xFD, 0};
  EXPECT_EQ(hexof(build_s_jog(buf, sizeof buf, 0xFD, 60, &turn, 1)),
            "FF FF 0C FD 06 FE 00 3C C0 02 0A FD");
  JogTag two[2] = {{512, kSetLedGreen, 1, 0}, {256, kSetLedRed, 2, 0}};
  EXPECT_EQ(hexof(build_s_jog(buf, sizeof buf, kBroadcastId, 60, two, 2)),
            "FF FF 10 FE 06 C0 3E 3C 00 02 04 01 00 01 10 02");
}

TEST(Codec, IJogExamples) {
  JogTag t = {512, kSetLedGreen, 0xFD, 60};
  EXPECT_EQ(hexof(build_i_jog(buf, sizeof buf, 0xFD, &t, 1)),
            "FF FF 0C FD 05 32 CC 00 02 04 FD 3C");
  JogTag turn = {320, kSetTurnMode | kSetLedBlue, 0xFD, 60};  // M-p46: PWM 320, SET 0x0A
  EXPECT_EQ(hexof(build_i_jog(buf, sizeof buf, 0xFD, &turn, 1)),
            "FF FF 0C FD 05 7E 80 40 01 0A FD 3C");
  JogTag two[2] = {{512, kSetLedGreen, 1, 60}, {256, kSetLedRed, 2, 90}};
  EXPECT_EQ(hexof(build_i_jog(buf, sizeof buf, kBroadcastId, two, 2)),
            "FF FF 11 FE 05 98 66 00 02 04 01 3C 00 01 10 02 5A");
}

TEST(Codec, ChecksumsIgnoreBitZero) {
  // §1 [INF]: torque free and LED off share their checksums.
  const uint8_t z = 0;
  std::string a = hexof(build_ram_write(buf, sizeof buf, 0xFD, ram::kTorqueControl, &z, 1));
  std::string b = hexof(build_ram_write(buf, sizeof buf, 0xFD, ram::kLedControl, &z, 1));
  EXPECT_EQ(a.substr(15, 5), "C0 3E");
  EXPECT_EQ(b.substr(15, 5), "C0 3E");
}

TEST(Codec, LimitsAndBadArguments) {
  EXPECT_EQ(build_stat(buf, 6, 1).error, CodecError::BufferTooSmall);
  EXPECT_EQ(build_stat(buf, sizeof buf, 0xFF).error, CodecError::BadArgument);
  EXPECT_EQ(build_ram_read(buf, sizeof buf, 1, 0, 0).error, CodecError::BadArgument);
  uint8_t big[kMaxDataSize] = {0};
  EXPECT_EQ(build_ram_write(buf, sizeof buf, 1, 0, big, kMaxDataSize - 2).size, kMaxPacketSize);
  EXPECT_EQ(build_ram_write(buf, sizeof buf, 1, 0, big, kMaxDataSize - 1).error,
            CodecError::TooLong);
  JogTag tags[54] = {};
  EXPECT_EQ(build_s_jog(buf, sizeof buf, kBroadcastId, 1, tags, 53).size, 7 + 1 + 4 * 53);
  EXPECT_EQ(build_s_jog(buf, sizeof buf, kBroadcastId, 1, tags, 54).error, CodecError::TooLong);
  EXPECT_EQ(build_i_jog(buf, sizeof buf, kBroadcastId, tags, 44).error, CodecError::TooLong);
  tags[0].jog = 0x8000;  // reserved bit
  EXPECT_EQ(build_s_jog(buf, sizeof buf, kBroadcastId, 1, tags, 1).error, CodecError::BadArgument);
  EXPECT_EQ(build_s_jog(buf, sizeof buf, kBroadcastId, 1, tags, 0).error, CodecError::BadArgument);
}

TEST(Codec, LittleEndian) {
  uint8_t b[2];
  put_le16(b, 0x621F);
  EXPECT_EQ(b[0], 0x1F);
  EXPECT_EQ(b[1], 0x62);
  EXPECT_EQ(get_le16(b), 0x621F);
}

}  // namespace
