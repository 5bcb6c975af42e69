// HerkuleX packet codec: build requests/ACKs with both checksums, parse a byte stream into packets.
// Pure functions and one incremental parser; used by the bus driver and by the host servo model.
// Portable C++14, no Arduino.h, no STL.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "herkulex/hx_protocol.h"

namespace redarm {
namespace herkulex {

enum class CodecError : uint8_t {
  Ok = 0,
  BufferTooSmall,  // the output buffer cannot hold the packet
  TooLong,         // the packet would exceed 223 bytes
  BadArgument,     // id out of range, zero servos, value out of its field
};

struct Checksums {
  uint8_t c1;
  uint8_t c2;
};

// §1: c1 = (size ^ id ^ cmd ^ data...) & 0xFE; c2 = ~(same) & 0xFE.
Checksums checksums(uint8_t size, uint8_t id, uint8_t cmd, const uint8_t* data, uint8_t len);

// Result of a build: bytes written (0 on error) and why.
struct BuildResult {
  uint8_t size;
  CodecError error;
};

// Any frame (request or ACK): header, size, id, cmd, checksums, data. `cmd` is the raw byte.
BuildResult build_packet(uint8_t* out, size_t cap, uint8_t id, uint8_t cmd, const uint8_t* data,
                         uint8_t len);

// Requests.
BuildResult build_ram_write(uint8_t* out, size_t cap, uint8_t id, uint8_t addr,
                            const uint8_t* bytes, uint8_t len);
BuildResult build_eep_write(uint8_t* out, size_t cap, uint8_t id, uint8_t addr,
                            const uint8_t* bytes, uint8_t len);
BuildResult build_ram_read(uint8_t* out, size_t cap, uint8_t id, uint8_t addr, uint8_t len);
BuildResult build_eep_read(uint8_t* out, size_t cap, uint8_t id, uint8_t addr, uint8_t len);
BuildResult build_stat(uint8_t* out, size_t cap, uint8_t id);
BuildResult build_reboot(uint8_t* out, size_t cap, uint8_t id);
BuildResult build_rollback(uint8_t* out, size_t cap, uint8_t id, bool skip_id, bool skip_baud);
// Convenience 1-byte RAM writes.
BuildResult build_torque(uint8_t* out, size_t cap, uint8_t id, Torque t);
BuildResult build_ack_policy(uint8_t* out, size_t cap, uint8_t id, AckPolicy p);
BuildResult build_clear_status(uint8_t* out, size_t cap, uint8_t id);  // RAM 48, 2, 00 00

// One servo's jog tag (§3.1). `jog` is the calibrated goal (0..1023) in position mode, or
// the PWM magnitude with bit 14 = negative in turn mode.
struct JogTag {
  uint16_t jog;
  uint8_t set;  // JogSet bits
  uint8_t id;
  uint8_t playtime_ticks;  // I_JOG only; S_JOG uses the shared playtime
};
// S_JOG: one playtime for all tags (synchronised). I_JOG: playtime per tag.
BuildResult build_s_jog(uint8_t* out, size_t cap, uint8_t id, uint8_t playtime_ticks,
                        const JogTag* tags, uint8_t n);
BuildResult build_i_jog(uint8_t* out, size_t cap, uint8_t id, const JogTag* tags, uint8_t n);

// ACKs (used by the servo model): plain 9-byte ACK, and the read ACK (11 + len bytes).
BuildResult build_ack(uint8_t* out, size_t cap, uint8_t id, Cmd request, uint8_t status_error,
                      uint8_t status_detail);
BuildResult build_read_ack(uint8_t* out, size_t cap, uint8_t id, Cmd request, uint8_t addr,
                           const uint8_t* bytes, uint8_t len, uint8_t status_error,
                           uint8_t status_detail);

// A parsed frame; `data` points into the parser's buffer (valid until the next feed()).
struct Packet {
  uint8_t size;
  uint8_t id;
  uint8_t cmd;
  const uint8_t* data;
  uint8_t len;  // size - 7
};

enum class ParseEvent : uint8_t {
  None = 0,     // byte consumed, no frame yet
  Packet,       // a complete, checksum-valid frame is available in packet()
  BadChecksum,  // a complete frame with a wrong checksum (header, size, id, cmd in packet())
  BadSize,      // the size byte is < 7 or > 223: the frame is dropped, resynchronising
  Overflow,     // a well-formed frame longer than this parser's buffer: skipped
};

// Incremental frame parser: feed bytes one at a time. The caller owns the buffer, so the
// firmware can keep it small (ACKs it expects) while the model takes any 223-byte request.
class Parser {
 public:
  Parser(uint8_t* buf, uint8_t cap) : buf_(buf), cap_(cap) { reset(); }
  ParseEvent feed(uint8_t b);
  void reset();  // drop a partial frame (garbage-check timeout, or a new transaction)
  bool in_frame() const { return state_ != kHunt; }
  const Packet& packet() const { return pkt_; }

 private:
  enum State : uint8_t { kHunt, kHeader2, kSize, kId, kCmd, kCs1, kCs2, kData };
  ParseEvent finish();
  uint8_t* buf_;
  uint8_t cap_;
  State state_;
  uint8_t size_;
  uint8_t id_;
  uint8_t cmd_;
  uint8_t cs1_;
  uint8_t cs2_;
  uint8_t got_;
  Packet pkt_;
};

// A decoded ACK: the two status bytes are the last data bytes (§2.2); read ACKs also carry
// addr, len and the register bytes.
struct Ack {
  uint8_t id;
  Cmd request;  // cmd & ~0x40
  uint8_t status_error;
  uint8_t status_detail;
  uint8_t addr;  // read ACKs only
  uint8_t len;   // read ACKs only: number of register bytes
  const uint8_t* bytes;  // read ACKs only
};
enum class AckError : uint8_t { Ok = 0, NotAnAck, BadLayout };
AckError decode_ack(const Packet& p, Ack* out);

// Little-endian helpers (§1).
inline uint16_t get_le16(const uint8_t* p) { return (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }
inline void put_le16(uint8_t* p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFF);
  p[1] = (uint8_t)(v >> 8);
}

}  // namespace herkulex
}  // namespace redarm
