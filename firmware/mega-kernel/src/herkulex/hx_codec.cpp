// HerkuleX packet codec: frame building with both checksums and the incremental frame parser.
#include "herkulex/hx_codec.h"

#include <string.h>

namespace redarm {
namespace herkulex {

Checksums checksums(uint8_t size, uint8_t id, uint8_t cmd, const uint8_t* data, uint8_t len) {
  uint8_t x = (uint8_t)(size ^ id ^ cmd);
  for (uint8_t i = 0; i < len; ++i) x ^= data[i];
  Checksums c;
  c.c1 = (uint8_t)(x & kChecksumMask);
  c.c2 = (uint8_t)(~x & kChecksumMask);
  return c;
}

BuildResult build_packet(uint8_t* out, size_t cap, uint8_t id, uint8_t cmd, const uint8_t* data,
                         uint8_t len) {
  BuildResult r = {0, CodecError::Ok};
  if (len > kMaxDataSize) {
    r.error = CodecError::TooLong;
    return r;
  }
  const uint8_t size = (uint8_t)(kMinPacketSize + len);
  if (cap < size) {
    r.error = CodecError::BufferTooSmall;
    return r;
  }
  // Data first: callers may build the payload in place at out + 7.
  if (len && data != out + kMinPacketSize) memmove(out + kMinPacketSize, data, len);
  const Checksums c = checksums(size, id, cmd, out + kMinPacketSize, len);
  out[0] = kHeaderByte;
  out[1] = kHeaderByte;
  out[2] = size;
  out[3] = id;
  out[4] = cmd;
  out[5] = c.c1;
  out[6] = c.c2;
  r.size = size;
  return r;
}

static bool id_ok(uint8_t id) { return id <= kBroadcastId; }

static BuildResult bad() {
  BuildResult r = {0, CodecError::BadArgument};
  return r;
}

static BuildResult build_write(uint8_t* out, size_t cap, uint8_t id, Cmd cmd, uint8_t addr,
                               const uint8_t* bytes, uint8_t len) {
  if (!id_ok(id) || len == 0) return bad();
  if (len > kMaxDataSize - 2) {
    BuildResult r = {0, CodecError::TooLong};
    return r;
  }
  if (cap < (size_t)kMinPacketSize + 2 + len) {
    BuildResult r = {0, CodecError::BufferTooSmall};
    return r;
  }
  memmove(out + kMinPacketSize + 2, bytes, len);
  out[kMinPacketSize] = addr;
  out[kMinPacketSize + 1] = len;
  return build_packet(out, cap, id, (uint8_t)cmd, out + kMinPacketSize, (uint8_t)(len + 2));
}

BuildResult build_ram_write(uint8_t* out, size_t cap, uint8_t id, uint8_t addr,
                            const uint8_t* bytes, uint8_t len) {
  return build_write(out, cap, id, Cmd::RamWrite, addr, bytes, len);
}

BuildResult build_eep_write(uint8_t* out, size_t cap, uint8_t id, uint8_t addr,
                            const uint8_t* bytes, uint8_t len) {
  return build_write(out, cap, id, Cmd::EepWrite, addr, bytes, len);
}

static BuildResult build_read(uint8_t* out, size_t cap, uint8_t id, Cmd cmd, uint8_t addr,
                              uint8_t len) {
  if (!id_ok(id) || len == 0) return bad();
  const uint8_t d[2] = {addr, len};
  return build_packet(out, cap, id, (uint8_t)cmd, d, 2);
}

BuildResult build_ram_read(uint8_t* out, size_t cap, uint8_t id, uint8_t addr, uint8_t len) {
  return build_read(out, cap, id, Cmd::RamRead, addr, len);
}

BuildResult build_eep_read(uint8_t* out, size_t cap, uint8_t id, uint8_t addr, uint8_t len) {
  return build_read(out, cap, id, Cmd::EepRead, addr, len);
}

BuildResult build_stat(uint8_t* out, size_t cap, uint8_t id) {
  if (!id_ok(id)) return bad();
  return build_packet(out, cap, id, (uint8_t)Cmd::Stat, nullptr, 0);
}

BuildResult build_reboot(uint8_t* out, size_t cap, uint8_t id) {
  if (!id_ok(id)) return bad();
  return build_packet(out, cap, id, (uint8_t)Cmd::Reboot, nullptr, 0);
}

BuildResult build_rollback(uint8_t* out, size_t cap, uint8_t id, bool skip_id, bool skip_baud) {
  if (!id_ok(id)) return bad();
  const uint8_t d[2] = {(uint8_t)(skip_id ? 1 : 0), (uint8_t)(skip_baud ? 1 : 0)};
  return build_packet(out, cap, id, (uint8_t)Cmd::Rollback, d, 2);
}

BuildResult build_torque(uint8_t* out, size_t cap, uint8_t id, Torque t) {
  const uint8_t v = (uint8_t)t;
  return build_ram_write(out, cap, id, ram::kTorqueControl, &v, 1);
}

BuildResult build_ack_policy(uint8_t* out, size_t cap, uint8_t id, AckPolicy p) {
  const uint8_t v = (uint8_t)p;
  return build_ram_write(out, cap, id, ram::kAckPolicy, &v, 1);
}

BuildResult build_clear_status(uint8_t* out, size_t cap, uint8_t id) {
  const uint8_t z[2] = {0, 0};
  return build_ram_write(out, cap, id, ram::kStatusError, z, 2);
}

BuildResult build_s_jog(uint8_t* out, size_t cap, uint8_t id, uint8_t playtime_ticks,
                        const JogTag* tags, uint8_t n) {
  if (!id_ok(id) || n == 0 || tags == nullptr) return bad();
  if (n > kSJogMaxServos) {
    BuildResult r = {0, CodecError::TooLong};
    return r;
  }
  const size_t size = kMinPacketSize + 1u + 4u * n;
  if (cap < size) {
    BuildResult r = {0, CodecError::BufferTooSmall};
    return r;
  }
  uint8_t* d = out + kMinPacketSize;
  d[0] = playtime_ticks;
  for (uint8_t i = 0; i < n; ++i) {
    if (tags[i].jog & 0x8000u) return bad();  // bit 15 is reserved
    put_le16(d + 1 + 4 * i, tags[i].jog);
    d[3 + 4 * i] = tags[i].set;
    d[4 + 4 * i] = tags[i].id;
  }
  return build_packet(out, cap, id, (uint8_t)Cmd::SJog, d, (uint8_t)(1 + 4 * n));
}

BuildResult build_i_jog(uint8_t* out, size_t cap, uint8_t id, const JogTag* tags, uint8_t n) {
  if (!id_ok(id) || n == 0 || tags == nullptr) return bad();
  if (n > kIJogMaxServos) {
    BuildResult r = {0, CodecError::TooLong};
    return r;
  }
  const size_t size = kMinPacketSize + 5u * n;
  if (cap < size) {
    BuildResult r = {0, CodecError::BufferTooSmall};
    return r;
  }
  uint8_t* d = out + kMinPacketSize;
  for (uint8_t i = 0; i < n; ++i) {
    if (tags[i].jog & 0x8000u) return bad();
    put_le16(d + 5 * i, tags[i].jog);
    d[2 + 5 * i] = tags[i].set;
    d[3 + 5 * i] = tags[i].id;
    d[4 + 5 * i] = tags[i].playtime_ticks;
  }
  return build_packet(out, cap, id, (uint8_t)Cmd::IJog, d, (uint8_t)(5 * n));
}

BuildResult build_ack(uint8_t* out, size_t cap, uint8_t id, Cmd request, uint8_t status_error,
                      uint8_t status_detail) {
  const uint8_t d[2] = {status_error, status_detail};
  return build_packet(out, cap, id, ack_of(request), d, 2);
}

BuildResult build_read_ack(uint8_t* out, size_t cap, uint8_t id, Cmd request, uint8_t addr,
                           const uint8_t* bytes, uint8_t len, uint8_t status_error,
                           uint8_t status_detail) {
  if (len > kMaxDataSize - 4) {
    BuildResult r = {0, CodecError::TooLong};
    return r;
  }
  if (cap < (size_t)11 + len) {
    BuildResult r = {0, CodecError::BufferTooSmall};
    return r;
  }
  uint8_t* d = out + kMinPacketSize;
  memmove(d + 2, bytes, len);
  d[0] = addr;
  d[1] = len;
  d[2 + len] = status_error;
  d[3 + len] = status_detail;
  return build_packet(out, cap, id, ack_of(request), d, (uint8_t)(len + 4));
}

AckError decode_ack(const Packet& p, Ack* out) {
  if ((p.cmd & kAckFlag) == 0) return AckError::NotAnAck;
  const uint8_t req = (uint8_t)(p.cmd & ~kAckFlag);
  if (req < (uint8_t)Cmd::EepWrite || req > (uint8_t)Cmd::Reboot) return AckError::NotAnAck;
  Ack a;
  a.id = p.id;
  a.request = (Cmd)req;
  a.addr = 0;
  a.len = 0;
  a.bytes = nullptr;
  if (a.request == Cmd::RamRead || a.request == Cmd::EepRead) {
    // addr, len, bytes[len], error, detail
    if (p.len < 4 || p.data[1] != p.len - 4) return AckError::BadLayout;
    a.addr = p.data[0];
    a.len = p.data[1];
    a.bytes = p.data + 2;
  } else if (p.len != 2) {
    return AckError::BadLayout;
  }
  a.status_error = p.data[p.len - 2];
  a.status_detail = p.data[p.len - 1];
  *out = a;
  return AckError::Ok;
}

}  // namespace herkulex
}  // namespace redarm
