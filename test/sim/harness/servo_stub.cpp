// The stand-in DRS-0101 bus (see servo_stub.h); the real models are the herkulex area's.
#include "servo_stub.h"

#include <math.h>
#include <string.h>

namespace vr {

static constexpr double kDegPerCount = 0.325;
static constexpr double kTick_s = 0.0112;
static constexpr double kReplyDelay_s = 0.0001;  // the servo's turnaround before its ACK

StubServoBus::StubServoBus(const uint8_t* ids, int n) : n_(n > 8 ? 8 : n) {
  memset(servos_, 0, sizeof(servos_));
  for (int i = 0; i < n_; i++) {
    Servo& s = servos_[i];
    s.id = ids[i];
    s.ram[0] = ids[i];
    s.ram[1] = 1;  // ACK policy: reply to reads
    s.ram[3] = 0x35;
    s.pos = s.from = s.goal = 512;
  }
}

double StubServoBus::angle_deg(int i) const { return (servos_[i].pos - 512) * kDegPerCount; }

void StubServoBus::receive(uint8_t byte, double t_s) {
  if (len_ > 0 && t_s - last_byte_t_ > 0.2) len_ = 0;  // garbage check period: drop a stale part
  last_byte_t_ = t_s;
  if (len_ < 2 && byte != 0xFF) {
    len_ = 0;
    return;
  }
  buf_[len_++] = byte;
  if (len_ == 3 && (buf_[2] < 7 || buf_[2] > 223)) len_ = 0;
  if (len_ >= 7 && len_ == buf_[2]) {
    packet(buf_, len_, t_s);
    len_ = 0;
  }
}

void StubServoBus::packet(const uint8_t* p, int size, double t_s) {
  uint8_t x = p[2] ^ p[3] ^ p[4];
  for (int i = 7; i < size; i++) x ^= p[i];
  bool ok = (x & 0xFE) == p[5] && ((~x) & 0xFE) == p[6];
  uint8_t pid = p[3], cmd = p[4];
  const uint8_t* d = p + 7;
  int n = size - 7;
  for (int i = 0; i < n_; i++) {
    Servo& s = servos_[i];
    if (pid != s.id && pid != 0xFE) continue;
    if (!ok) {
      s.ram[48] |= 0x08;
      s.ram[49] |= 0x04;
      continue;
    }
    bool bcast = pid == 0xFE;
    if (cmd == 0x03 && n >= 2) {  // RAM_WRITE
      for (int k = 0; k < d[1] && 2 + k < n && d[0] + k < 80; k++) {
        int a = d[0] + k;
        if (a == 52 && d[2 + k] == 0x60 && (s.ram[48] & s.ram[3])) continue;  // refused
        if (a == 48 || a == 49) s.ram[a] = d[2 + k] & (a == 49 ? 0x3C : 0x7F);
        else s.ram[a] = d[2 + k];
      }
      if (!bcast && s.ram[1] == 2) reply(s, cmd, nullptr, 0, t_s);
    } else if (cmd == 0x04 && n >= 2) {  // RAM_READ
      uint8_t r[64];
      int len = d[1] > 60 ? 60 : d[1];
      r[0] = d[0];
      r[1] = (uint8_t)len;
      uint16_t pos = (uint16_t)lround(s.pos);
      s.ram[58] = s.ram[60] = pos & 0xFF;
      s.ram[59] = s.ram[61] = pos >> 8;
      for (int k = 0; k < len; k++) r[2 + k] = d[0] + k < 80 ? s.ram[d[0] + k] : 0;
      if (!bcast && s.ram[1] >= 1) reply(s, cmd, r, 2 + len, t_s);
    } else if (cmd == 0x07) {  // STAT: always answered
      reply(s, cmd, nullptr, 0, t_s);
    } else if (cmd == 0x05 || cmd == 0x06) {  // I_JOG, S_JOG
      int tag = cmd == 0x05 ? 5 : 4;
      const uint8_t* t = cmd == 0x05 ? d : d + 1;
      for (int k = 0; (k + 1) * tag <= (cmd == 0x05 ? n : n - 1); k++) {
        const uint8_t* g = t + k * tag;
        if (g[3] != s.id || (g[2] & 0x21) || s.ram[52] != 0x60) continue;
        double play = (cmd == 0x05 ? g[4] : d[0]) * kTick_s;
        s.from = s.pos;
        s.goal = (g[0] | (g[1] << 8)) & 0x3FF;
        s.t0 = t_s;
        s.t1 = t_s + play;
      }
      if (!bcast && s.ram[1] == 2) reply(s, cmd, nullptr, 0, t_s);
    } else if (cmd == 0x09) {  // REBOOT
      s.ram[52] = 0;
      s.ram[48] = s.ram[49] = 0;
      s.goal = s.from = s.pos;
    } else {
      s.ram[48] |= 0x08;
      s.ram[49] |= 0x08;
    }
  }
}

void StubServoBus::reply(Servo& s, uint8_t cmd, const uint8_t* data, int n, double t_s) {
  if (s.silent) return;
  uint8_t p[80];
  int size = 7 + n + 2;
  p[0] = p[1] = 0xFF;
  p[2] = (uint8_t)size;
  p[3] = s.id;
  p[4] = cmd | 0x40;
  for (int i = 0; i < n; i++) p[7 + i] = data[i];
  uint8_t detail = s.ram[49] & 0x3C;
  if (s.pos != s.goal) detail |= 0x01;
  if (fabs(s.pos - s.goal) < 3) detail |= 0x02;
  if (s.ram[52] == 0x60) detail |= 0x40;
  p[7 + n] = s.ram[48];
  p[8 + n] = detail;
  uint8_t x = p[2] ^ p[3] ^ p[4];
  for (int i = 7; i < size; i++) x ^= p[i];
  p[5] = x & 0xFE;
  p[6] = (~x) & 0xFE;
  if (s.corrupt_rate > 0) {
    rng_ = rng_ * 1103515245u + 12345u;
    if ((rng_ >> 16) % 1000 < s.corrupt_rate * 1000) p[7 + (rng_ % (size - 7))] ^= 0x5A;
  }
  for (int i = 0; i < size && out_len_ < 1024; i++) {
    out_[out_len_] = p[i];
    out_t_[out_len_++] = t_s + kReplyDelay_s;
  }
}

int StubServoBus::take_reply(double t_s, uint8_t* out, int max) {
  int k = 0;
  while (k < out_len_ && k < max && out_t_[k] <= t_s) {
    out[k] = out_[k];
    k++;
  }
  memmove(out_, out_ + k, out_len_ - k);
  memmove(out_t_, out_t_ + k, (out_len_ - k) * sizeof(double));
  out_len_ -= k;
  return k;
}

void StubServoBus::advance(double t_s) {
  for (int i = 0; i < n_; i++) {
    Servo& s = servos_[i];
    if (s.ram[52] != 0x60 || s.pos == s.goal) continue;
    if ((s.ram[48] & s.ram[3]) != 0) {  // torque policy: an error releases the joint
      s.ram[52] = 0;
      continue;
    }
    double f = s.t1 <= s.t0 ? 1.0 : (t_s - s.t0) / (s.t1 - s.t0);
    if (f >= 1) f = 1;
    // quantised to the 0.325-degree count, as the servo reports it
    s.pos = floor(s.from + (s.goal - s.from) * f + 0.5);
    if (f >= 1) s.pos = s.goal;
  }
}

bool StubServoBus::inject(int i, const char* what, double arg, char* msg, int len) {
  if (i < 0 || i >= n_) return false;
  Servo& s = servos_[i];
  if (!strcmp(what, "silent")) s.silent = arg != 0;
  else if (!strcmp(what, "corrupt")) s.corrupt_rate = arg;
  else if (!strcmp(what, "overload")) s.ram[48] |= 0x10;
  else if (!strcmp(what, "overheat")) s.ram[48] |= 0x04;
  else if (!strcmp(what, "push")) s.pos = s.goal = s.from = s.pos + arg / kDegPerCount;
  else if (!strcmp(what, "clear")) s.silent = false, s.corrupt_rate = 0, s.ram[48] = 0;
  else return false;
  if ((s.ram[48] & s.ram[3]) != 0) s.ram[52] = 0;  // released at once
  return true;
}

}  // namespace vr
