// A minimal stand-in for the herkulex area's DRS-0101 models (test/sim/models/), used only
// when those are absent: framing and checksums, torque, S_JOG/I_JOG, STAT, RAM reads, faults.
#pragma once

#include <stdint.h>

namespace vr {

class StubServoBus {
 public:
  StubServoBus(const uint8_t* ids, int n);
  void receive(uint8_t byte, double t_s);             // one byte from the MCU's TX1
  int take_reply(double t_s, uint8_t* out, int max);  // bytes the servos have put on the wire
  void advance(double t_s);                           // motion
  int count() const { return n_; }
  uint8_t id(int i) const { return servos_[i].id; }
  double angle_deg(int i) const;
  // "silent on|off", "corrupt RATE", "overload", "overheat", "push DEG", "clear" for servo i
  bool inject(int i, const char* what, double arg, char* msg, int len);

 private:
  struct Servo {
    uint8_t id;
    uint8_t ram[80];
    double pos;  // counts, continuous
    double from, goal;
    double t0, t1;
    bool silent;
    double corrupt_rate;
  };
  void packet(const uint8_t* p, int size, double t_s);
  void reply(Servo& s, uint8_t cmd, const uint8_t* data, int n, double t_s);
  Servo servos_[8];
  int n_;
  uint8_t buf_[256];
  int len_ = 0;
  double last_byte_t_ = 0;
  uint8_t out_[1024];
  double out_t_[1024];
  int out_len_ = 0;
  uint32_t rng_ = 12345;
};

}  // namespace vr
