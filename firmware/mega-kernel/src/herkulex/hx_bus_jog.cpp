// The S_JOG path from joint radians: the range check on the angles' bits, the header sent
// while its body is computed, and the pending jog sent when the bus frees.
#include <string.h>

#include "common/float_bits.h"
#include "herkulex/hx_bus.h"

namespace redarm {
namespace herkulex {

namespace {
inline bool reached(uint32_t now_us, uint32_t t_us) { return (int32_t)(now_us - t_us) >= 0; }
constexpr uint8_t kJogHeaderBytes = 5;  // FF FF size id cmd: the same for every jog of count_

}  // namespace

// The count test of move_rad's conversion (below), for one angle.
bool Bus::count_ok(uint8_t i, float rad) const {
  const float f = rad * rad_scale_[i] + count_offset_[i];
  uint32_t bits;
  memcpy(&bits, &f, sizeof(bits));
  return bits >= lo_bits_[i] && bits <= hi_bits_[i];
}

// The angles whose counts pass count_ok, as an interval of order keys: the count is a
// monotone function of the angle (each float operation rounds monotonically) and the test
// an interval on it, so the passing angles are one interval, found by bisection from a
// passing angle. Then move_rad tests two integers per joint and can send the header before
// any count is computed. The seed fails only for a range no angle reaches (or an offset of
// -0, where the interval argument breaks): the joint is then tested on its count.
void Bus::refresh_rad_bounds(uint8_t i) {
  rad_exact_all_ = (uint8_t)((1u << count_) - 1u);
  rad_exact_ &= (uint8_t)~(1u << i);
  const float o = count_offset_[i], s = rad_scale_[i];
  const float seed = ((lo_f_[i] + hi_f_[i]) * 0.5f - o) / s;
  uint32_t ob;
  memcpy(&ob, &o, sizeof(ob));
  if (ob == 0x80000000u || !(seed == seed) || !count_ok(i, seed)) return;
  const int32_t k0 = float_order(seed);
  // Where the edges are about (a few keys off): brackets of a few keys around them save
  // most of the bisection (~27,500 cycles a joint on the AVR from the whole key range, ~7 ms
  // for the four of an init in one loop pass).
  const float a = (lo_f_[i] - o) / s, b = (hi_f_[i] - o) / s;
  const int32_t ka = float_order(a), kb = float_order(b);
  rad_lo_key_[i] = edge_key(i, k0, -kOrderInf, ka < kb ? ka : kb);
  rad_hi_key_[i] = edge_key(i, k0, kOrderInf, ka < kb ? kb : ka);
  rad_exact_ |= (uint8_t)(1u << i);
}

namespace {
inline bool strictly_between(int32_t x, int32_t a, int32_t b) {
  return a < b ? (a < x && x < b) : (b < x && x < a);
}
inline uint32_t key_distance(int32_t a, int32_t b) {
  return a < b ? (uint32_t)b - (uint32_t)a : (uint32_t)a - (uint32_t)b;
}
}  // namespace

// The last passing key going from `in` (passes) toward `out` (fails, or the infinity no
// angle passes at), by bisection: `in` passes and `out` fails throughout, so on one interval
// of passing keys the answer is exact. `guess` only narrows the start, when it checks out.
int32_t Bus::edge_key(uint8_t i, int32_t in, int32_t out, int32_t guess) const {
  constexpr int32_t kNear = 16;
  const int32_t toward = out > in ? 1 : -1;
  const int32_t g_in = guess - toward * kNear, g_out = guess + toward * kNear;
  if (strictly_between(g_in, in, out) && count_ok(i, float_of_order(g_in))) in = g_in;
  if (strictly_between(g_out, in, out) && !count_ok(i, float_of_order(g_out))) out = g_out;
  while (key_distance(in, out) > 1u) {
    const int32_t lo = in < out ? in : out;
    const int32_t mid = (int32_t)((uint32_t)lo + key_distance(in, out) / 2u);
    if (count_ok(i, float_of_order(mid))) in = mid;
    else out = mid;
  }
  return in;
}

void Bus::queue_jog(const uint16_t* counts, float duration_ms, uint32_t now_us) {
  memcpy(jog_count_, counts, sizeof(uint16_t) * count_);
  jog_ticks_ = ms_to_ticks(duration_ms);
  jog_pending_ = true;
  start_next(now_us);
}

HxError Bus::move_rad(const float* joint_rad, float duration_ms, uint32_t now_us) {
  if (!joint_rad) return HxError::BadArgument;
  const HxError e = move_check(duration_ms);
  if (e != HxError::Ok) return e;
  const bool exact = rad_exact_ == rad_exact_all_;
  for (uint8_t i = 0, bit = 1; i < count_; ++i, bit = (uint8_t)(bit << 1)) {
    // The same answer as count_ok (refresh_rad_bounds): NaN's key lies beyond both infinities.
    bool ok;
    if (exact || (rad_exact_ & bit)) {
      const int32_t k = float_order(joint_rad[i]);
      ok = k >= rad_lo_key_[i] && k <= rad_hi_key_[i];
    } else {
      ok = count_ok(i, joint_rad[i]);
    }
    if (!ok) return joint_rad[i] == joint_rad[i] ? HxError::OutOfRange : HxError::BadArgument;
  }
  // What start_next would do with a pending jog now: send it at once (no stop pending, the
  // UART and the gap done, no transaction in flight but a poll's reply).
  const bool now =
      !stop_pending_ && reached(now_us, tx_free_us_) && (!waiting_ || unit_ == kUnitPoll);
  if (now && exact) {
    // Valid in full: the fixed header goes out first, and the counts, the ticks and the
    // checksum are worked out while it is on the wire. On the AVR the body is in the TX ring
    // ~3,500 cycles after the first byte started, and is needed ~5,400 cycles after (when
    // the fifth byte leaves the UDR), so the packet runs without a gap and the whole of it
    // arrives ~2,900 cycles sooner. (Were an interrupt storm to open a gap, the servo keeps
    // a partial packet for its garbage check period, 11.2 ms or more.)
    const uint8_t size = (uint8_t)(kMinPacketSize + 1 + 4 * count_);
    tx_[0] = kHeaderByte;
    tx_[1] = kHeaderByte;
    tx_[2] = size;
    tx_[3] = kBroadcastId;
    tx_[4] = (uint8_t)Cmd::SJog;
    link_->write(tx_, kJogHeaderBytes);
    to_counts(joint_rad, jog_count_);
    jog_ticks_ = ms_to_ticks(duration_ms);
    jog_body();
    link_->write(tx_ + kJogHeaderBytes, (uint8_t)(size - kJogHeaderBytes));
    ++stats_.requests;
    tx_free_us_ = now_us + wire_us(size) + cfg_.gap_us;
    ++stats_.jogs;
    jog_pending_ = false;
    return HxError::Ok;
  }
  uint16_t counts[kMaxServos];
  to_counts(joint_rad, counts);
  queue_jog(counts, duration_ms, now_us);
  return HxError::Ok;
}

// count + 0.5 straight from radians (one multiplication and one addition per joint), for
// angles that passed the range test.
void Bus::to_counts(const float* joint_rad, uint16_t* counts) const {
  for (uint8_t i = 0; i < count_; ++i) {
    const float f = joint_rad[i] * rad_scale_[i] + count_offset_[i];
    const uint16_t n = (uint16_t)f, hi = servo_[i].max_count;
    counts[i] = n > hi ? hi : n;
  }
}

// The bytes of build_s_jog(tx_, .., kBroadcastId, ticks, tags, n) after the header, written
// straight into tx_ with the checksum folded in on the way: the tag array and the codec's
// passes over it were ~1000 cycles on the AVR before a jog's first byte went out
// (test_herkulex compares the two). Returns the packet's size, 0 when nothing can be sent.
uint8_t Bus::jog_body() {
  const uint8_t ticks = stop_pending_ ? 0 : jog_ticks_;
  uint8_t* d = tx_ + kMinPacketSize;
  d[0] = ticks;
  uint8_t x = ticks, n = 0;
  bool ok = true;
  for (uint8_t i = 0; i < count_; ++i) {
    if (stop_pending_ && !servo_[i].seen) continue;
    const uint16_t jog = stop_pending_ ? servo_[i].count : jog_count_[i];
    ok = ok && !(jog & 0x8000u);  // bit 15 is reserved
    uint8_t* t = d + 1 + 4 * n++;
    put_le16(t, jog);
    t[2] = stop_pending_ ? (uint8_t)kSetStop : (uint8_t)kSetLedGreen;
    t[3] = cal_[i].id;
    x ^= (uint8_t)(t[0] ^ t[1] ^ t[2] ^ t[3]);
  }
  if (!ok || n == 0) return 0;
  const uint8_t size = (uint8_t)(kMinPacketSize + 1 + 4 * n);
  x ^= (uint8_t)(size ^ kBroadcastId ^ (uint8_t)Cmd::SJog);
  tx_[5] = (uint8_t)(x & kChecksumMask);
  tx_[6] = (uint8_t)(~x & kChecksumMask);
  return size;
}

void Bus::send_jog(uint32_t now_us) {
  const uint8_t size = jog_body();
  if (size == 0) {
    stop_pending_ = jog_pending_ = false;  // cannot happen with validated counts
    return;
  }
  tx_[0] = kHeaderByte;
  tx_[1] = kHeaderByte;
  tx_[2] = size;
  tx_[3] = kBroadcastId;
  tx_[4] = (uint8_t)Cmd::SJog;
  send(kUnitNone, 0, 0, now_us);
  ++stats_.jogs;
  stop_pending_ = jog_pending_ = false;
}

}  // namespace herkulex
}  // namespace redarm
