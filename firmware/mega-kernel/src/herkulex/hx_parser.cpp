// Incremental HerkuleX frame parser: header hunt, size check, checksum check, resync.
#include "herkulex/hx_codec.h"

namespace redarm {
namespace herkulex {

void Parser::reset() {
  state_ = kHunt;
  size_ = id_ = cmd_ = cs1_ = cs2_ = got_ = 0;
  pkt_.size = pkt_.id = pkt_.cmd = pkt_.len = 0;
  pkt_.data = buf_;
}

ParseEvent Parser::feed(uint8_t b) {
  switch (state_) {
    case kHunt:
      if (b == kHeaderByte) state_ = kHeader2;
      return ParseEvent::None;
    case kHeader2:
      state_ = (b == kHeaderByte) ? kSize : kHunt;
      return ParseEvent::None;
    case kSize:
      // A third 0xFF is not a valid size (223 max): treat runs of FF as a longer header.
      if (b == kHeaderByte) return ParseEvent::None;
      if (b < kMinPacketSize || b > kMaxPacketSize) {
        state_ = kHunt;
        return ParseEvent::BadSize;
      }
      size_ = b;
      state_ = kId;
      return ParseEvent::None;
    case kId:
      id_ = b;
      state_ = kCmd;
      return ParseEvent::None;
    case kCmd:
      cmd_ = b;
      state_ = kCs1;
      return ParseEvent::None;
    case kCs1:
      cs1_ = b;
      state_ = kCs2;
      return ParseEvent::None;
    case kCs2:
      cs2_ = b;
      got_ = 0;
      if (size_ == kMinPacketSize) return finish();
      state_ = kData;
      return ParseEvent::None;
    case kData:
      if (got_ < cap_) buf_[got_] = b;
      ++got_;
      if (got_ == size_ - kMinPacketSize) return finish();
      return ParseEvent::None;
  }
  state_ = kHunt;
  return ParseEvent::None;
}

ParseEvent Parser::finish() {
  state_ = kHunt;
  pkt_.size = size_;
  pkt_.id = id_;
  pkt_.cmd = cmd_;
  pkt_.data = buf_;
  pkt_.len = (uint8_t)(size_ - kMinPacketSize);
  if (pkt_.len > cap_) {
    pkt_.len = 0;
    return ParseEvent::Overflow;
  }
  const Checksums c = checksums(size_, id_, cmd_, buf_, pkt_.len);
  if (c.c1 != cs1_ || c.c2 != cs2_) return ParseEvent::BadChecksum;
  return ParseEvent::Packet;
}

}  // namespace herkulex
}  // namespace redarm
