// HerkuleX DRS-0101 protocol constants: frame limits, commands, registers, status bits, units.
// Facts from shared/reference/herkulex-drs0101.md (section numbers in the comments).
// Portable C++14, no Arduino.h, no STL.
#pragma once

#include <stdint.h>

namespace redarm {
namespace herkulex {

// §1 frame: FF FF size id cmd cs1 cs2 data...
constexpr uint8_t kHeaderByte = 0xFF;
constexpr uint8_t kBroadcastId = 0xFE;  // never assignable; only STAT to it is answered
constexpr uint8_t kMaxId = 0xFD;
constexpr uint8_t kMinPacketSize = 7;
constexpr uint8_t kMaxPacketSize = 223;  // the manual's "233" is a typo: beyond 223 is dropped
constexpr uint8_t kMaxDataSize = kMaxPacketSize - kMinPacketSize;  // 216
constexpr uint8_t kAckFlag = 0x40;  // ACK cmd = request cmd | 0x40
constexpr uint8_t kChecksumMask = 0xFE;  // both checksums drop bit 0

// §2.1 command codes (requests; ACKs are | kAckFlag).
enum class Cmd : uint8_t {
  EepWrite = 0x01,
  EepRead = 0x02,
  RamWrite = 0x03,
  RamRead = 0x04,
  IJog = 0x05,
  SJog = 0x06,
  Stat = 0x07,
  Rollback = 0x08,
  Reboot = 0x09,
};
inline uint8_t ack_of(Cmd c) { return (uint8_t)((uint8_t)c | kAckFlag); }

// §4.3/§4.4 RAM register addresses (EEP address = RAM address + 6 for RAM 0..47).
namespace ram {
constexpr uint8_t kId = 0;
constexpr uint8_t kAckPolicy = 1;
constexpr uint8_t kAlarmLedPolicy = 2;
constexpr uint8_t kTorquePolicy = 3;
constexpr uint8_t kMaxTemperature = 5;
constexpr uint8_t kMinVoltage = 6;
constexpr uint8_t kMaxVoltage = 7;
constexpr uint8_t kAccelerationRatio = 8;
constexpr uint8_t kMaxAccelerationTime = 9;
constexpr uint8_t kMinPosition = 20;  // 2 bytes
constexpr uint8_t kMaxPosition = 22;  // 2 bytes
constexpr uint8_t kLedBlinkPeriod = 38;
constexpr uint8_t kAdcFaultCheckPeriod = 39;
constexpr uint8_t kPacketGarbageCheckPeriod = 40;
constexpr uint8_t kStopDetectionPeriod = 41;
constexpr uint8_t kOverloadDetectionPeriod = 42;
constexpr uint8_t kStopThreshold = 43;
constexpr uint8_t kInpositionMargin = 44;
constexpr uint8_t kCalibrationDifference = 47;
constexpr uint8_t kStatusError = 48;
constexpr uint8_t kStatusDetail = 49;
constexpr uint8_t kTorqueControl = 52;
constexpr uint8_t kLedControl = 53;
constexpr uint8_t kVoltage = 54;
constexpr uint8_t kTemperature = 55;
constexpr uint8_t kCurrentControlMode = 56;
constexpr uint8_t kTick = 57;
constexpr uint8_t kCalibratedPosition = 58;  // 2 bytes, 10 bits valid (mask 0x3FF)
constexpr uint8_t kAbsolutePosition = 60;    // 2 bytes
constexpr uint8_t kDifferentialPosition = 62;
constexpr uint8_t kPwm = 64;
constexpr uint8_t kAbsoluteGoalPosition = 68;
constexpr uint8_t kDesiredTrajectoryPosition = 70;
constexpr uint8_t kDesiredVelocity = 72;
constexpr uint8_t kSize = 74;
}  // namespace ram

namespace eep {
constexpr uint8_t kModelNo1 = 0;
constexpr uint8_t kModelNo2 = 1;
constexpr uint8_t kVersion1 = 2;
constexpr uint8_t kVersion2 = 3;
constexpr uint8_t kBaudRate = 4;
constexpr uint8_t kRamMirrorOffset = 6;  // EEP addr = RAM addr + 6 for RAM 0..47
constexpr uint8_t kSize = 54;
}  // namespace eep

// §2.3 Status Error (RAM 48) bits.
enum StatusError : uint8_t {
  kErrInputVoltage = 0x01,
  kErrPotLimit = 0x02,
  kErrTemperature = 0x04,
  kErrInvalidPacket = 0x08,
  kErrOverload = 0x10,
  kErrDriverFault = 0x20,
  kErrEepDistorted = 0x40,
};

// §2.4 Status Detail (RAM 49) bits.
enum StatusDetail : uint8_t {
  kDetMoving = 0x01,
  kDetInposition = 0x02,
  kDetChecksumError = 0x04,
  kDetUnknownCommand = 0x08,
  kDetExceedRegRange = 0x10,
  kDetGarbage = 0x20,
  kDetMotorOn = 0x40,
};
constexpr uint8_t kDetReadOnlyMask = kDetMoving | kDetInposition | kDetMotorOn;

// §4.4 Torque Control (RAM 52) values.
enum class Torque : uint8_t { Free = 0x00, Brake = 0x40, On = 0x60 };

// §2.2 ACK Policy (RAM 1).
enum class AckPolicy : uint8_t { None = 0, ReadsOnly = 1, All = 2 };

// §3.1 SET byte of a jog tag.
enum JogSet : uint8_t {
  kSetStop = 0x01,
  kSetTurnMode = 0x02,  // 0 = position control
  kSetLedGreen = 0x04,
  kSetLedBlue = 0x08,
  kSetLedRed = 0x10,
  kSetJogInvalid = 0x20,
};

// §5.1 / §3.2 units and limits.
constexpr float kDegPerCount = 0.325f;
constexpr uint16_t kCenterCount = 512;
constexpr uint16_t kMaxCount = 1023;
constexpr uint16_t kDefaultMinCount = 21;    // -159.8 deg, EEP default Min Position
constexpr uint16_t kDefaultMaxCount = 1002;  // +159.8 deg, EEP default Max Position
constexpr uint8_t kFactoryMaxTemperatureRaw = 0xDE;  // EEP 11 default (~85 C)
constexpr uint8_t kFactoryMinVoltageRaw = 0x5B;      // EEP 12 default, 6.714 V
constexpr uint8_t kFactoryMaxVoltageRaw = 0x89;      // EEP 13 default, 10 V
constexpr float kTickMs = 11.2f;             // playtime and period unit
constexpr uint8_t kMaxPlaytimeTicks = 0xFE;  // 2844.8 ms
constexpr float kMaxSpeedDegPerS = 60.0f / 0.166f;  // DRS-0101: 0.166 s / 60 deg = 361 deg/s
constexpr uint8_t kSJogMaxServos = 53;
constexpr uint8_t kIJogMaxServos = 43;

}  // namespace herkulex
}  // namespace redarm
