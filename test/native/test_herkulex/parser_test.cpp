// The frame parser and ACK decoder on good, corrupted, short and garbage input.
#include <gtest/gtest.h>

#include "herkulex/hx_codec.h"
#include "hx_test_util.h"

using namespace redarm::herkulex;
using hxtest::hex;

namespace {

struct Feed {
  uint8_t buf[32];
  Parser p{buf, sizeof buf};
  std::vector<ParseEvent> events;
  void bytes(const std::vector<uint8_t>& v) {
    for (uint8_t b : v) {
      ParseEvent e = p.feed(b);
      if (e != ParseEvent::None) events.push_back(e);
    }
  }
};

TEST(Parser, ReadAckDecodes) {
  Feed f;
  f.bytes(hex("FF FF 0D FD 44 B2 4C 3A 02 1F 62 00 42"));
  ASSERT_EQ(f.events.size(), 1u);
  ASSERT_EQ(f.events[0], ParseEvent::Packet);
  Ack a;
  ASSERT_EQ(decode_ack(f.p.packet(), &a), AckError::Ok);
  EXPECT_EQ(a.id, 0xFD);
  EXPECT_EQ(a.request, Cmd::RamRead);
  EXPECT_EQ(a.addr, 0x3A);
  EXPECT_EQ(a.len, 2);
  EXPECT_EQ(get_le16(a.bytes) & 0x3FF, 543);
  EXPECT_EQ(a.status_error, 0);
  EXPECT_EQ(a.status_detail, 0x42);
}

TEST(Parser, StatAckDecodes) {
  Feed f;
  f.bytes(hex("FF FF 09 FD 47 F2 0C 00 40"));
  ASSERT_EQ(f.events, std::vector<ParseEvent>{ParseEvent::Packet});
  Ack a;
  ASSERT_EQ(decode_ack(f.p.packet(), &a), AckError::Ok);
  EXPECT_EQ(a.request, Cmd::Stat);
  EXPECT_EQ(a.status_detail, kDetMotorOn);
}

TEST(Parser, EveryCorruptedByteIsCaughtUnlessOnlyBitZero) {
  const std::vector<uint8_t> good = hex("FF FF 0C FD 44 C2 3C 35 01 01 00 42");
  for (size_t i = 2; i < good.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> bad = good;
      bad[i] ^= (uint8_t)(1u << bit);
      Feed f;
      f.bytes(bad);
      f.bytes(hex("55 55 55 55 55 55 55 55 55 55 55 55"));  // flush a lengthened frame
      const bool packet = !f.events.empty() && f.events[0] == ParseEvent::Packet;
      // Bit 0 of a checksummed byte is invisible (§1); a flipped checksum byte never is.
      // A changed size byte changes the frame's extent, which the checksums then see.
      const bool invisible = bit == 0 && i != 5 && i != 6 && i != 2;
      EXPECT_EQ(packet, invisible) << "byte " << i << " bit " << bit;
    }
}

TEST(Parser, ShortFrameWaitsAndResetDropsIt) {
  Feed f;
  f.bytes(hex("FF FF 09 FD 47 F2 0C 00"));
  EXPECT_TRUE(f.events.empty());
  EXPECT_TRUE(f.p.in_frame());
  f.p.reset();
  EXPECT_FALSE(f.p.in_frame());
  f.bytes(hex("FF FF 09 FD 47 F2 0C 00 40"));
  EXPECT_EQ(f.events, std::vector<ParseEvent>{ParseEvent::Packet});
}

TEST(Parser, GarbageThenFrameResynchronises) {
  Feed f;
  f.bytes(hex("00 13 FF 37 FF FF 00 FF FF FF FF 09 FD 47 F2 0C 00 40"));
  ASSERT_EQ(f.events.size(), 2u);
  EXPECT_EQ(f.events[0], ParseEvent::BadSize);  // FF FF 00
  EXPECT_EQ(f.events[1], ParseEvent::Packet);   // a run of FF is one long header
}

TEST(Parser, BadSizesAreRejected) {
  for (uint8_t size : {0, 6, 224, 250}) {
    Feed f;
    f.bytes({0xFF, 0xFF, size});
    EXPECT_EQ(f.events, std::vector<ParseEvent>{ParseEvent::BadSize}) << (int)size;
  }
}

TEST(Parser, OverlongFrameIsSkippedWithoutOverrun) {
  uint8_t small[4];
  Parser p(small, sizeof small);
  uint8_t out[64];
  uint8_t data[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  BuildResult r = build_packet(out, sizeof out, 1, 0x44, data, 8);
  ParseEvent last = ParseEvent::None;
  for (uint8_t i = 0; i < r.size; ++i) last = p.feed(out[i]);
  EXPECT_EQ(last, ParseEvent::Overflow);
  r = build_packet(out, sizeof out, 1, 0x47, data, 2);
  for (uint8_t i = 0; i < r.size; ++i) last = p.feed(out[i]);
  EXPECT_EQ(last, ParseEvent::Packet);
}

TEST(Parser, MaxSizeFrameRoundTrips) {
  static uint8_t big[kMaxDataSize];
  Parser p(big, sizeof big);
  uint8_t out[kMaxPacketSize];
  uint8_t data[kMaxDataSize];
  for (int i = 0; i < kMaxDataSize; ++i) data[i] = (uint8_t)(i * 7);
  BuildResult r = build_packet(out, sizeof out, 3, 0x43, data, kMaxDataSize);
  ASSERT_EQ(r.size, 223);
  ParseEvent last = ParseEvent::None;
  for (uint8_t i = 0; i < r.size; ++i) last = p.feed(out[i]);
  ASSERT_EQ(last, ParseEvent::Packet);
  EXPECT_EQ(p.packet().len, kMaxDataSize);
  EXPECT_EQ(memcmp(p.packet().data, data, kMaxDataSize), 0);
}

TEST(Parser, DecodeRejectsBadLayouts) {
  Feed f;
  Ack a;
  f.bytes(hex("FF FF 07 FD 07 FC 02"));  // a request, not an ACK
  EXPECT_EQ(decode_ack(f.p.packet(), &a), AckError::NotAnAck);
  uint8_t out[32];
  const uint8_t d[3] = {0x35, 0x05, 0x00};  // read ACK whose len disagrees with its size
  BuildResult r = build_packet(out, sizeof out, 1, 0x44, d, 3);
  Feed g;
  g.bytes(std::vector<uint8_t>(out, out + r.size));
  EXPECT_EQ(decode_ack(g.p.packet(), &a), AckError::BadLayout);
  const uint8_t one[1] = {0};
  r = build_packet(out, sizeof out, 1, 0x47, one, 1);  // STAT ACK with one status byte
  Feed h;
  h.bytes(std::vector<uint8_t>(out, out + r.size));
  EXPECT_EQ(decode_ack(h.p.packet(), &a), AckError::BadLayout);
  r = build_packet(out, sizeof out, 1, 0x4C, one, 1);  // 0x0C CALSET: not a DRS-0101 command
  Feed k;
  k.bytes(std::vector<uint8_t>(out, out + r.size));
  EXPECT_EQ(decode_ack(k.p.packet(), &a), AckError::NotAnAck);
}

}  // namespace
