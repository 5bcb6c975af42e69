// Board seam: the three UARTs as byte rings (USB, Wi-Fi, servo bus), with real-time bytes
// picked out in the receive interrupt of the two command ports.
#pragma once

#include <stdint.h>

namespace redarm {
namespace board {

enum Port : uint8_t { kPortUsb = 0, kPortWifi = 1, kPortBus = 2 };
constexpr uint8_t kCommandPorts = 2;  // USB and Wi-Fi take command lines

// Real-time flags set by the receive interrupt (execution context: ISR) and taken by the loop.
// kRtEmergency: a line "M112" came in (protocol/emergency_scan.h); its line still follows.
enum Realtime : uint8_t { kRtStop = 0x01, kRtStatus = 0x02, kRtEmergency = 0x04 };

void serial_begin(Port port, uint32_t baud);
// Numbered-line mode of a command port: a real-time byte then counts only between lines
// (after '\n' or '\r'); inside a line it is taken for corruption and damages the line (the
// loop sees kDamageByte), since a flipped bit turns ' ' into '!'.
void serial_set_strict_realtime(Port port, bool strict);
constexpr uint8_t kDamageByte = 0x01;
// Where received bytes were lost (the ring full, or the UART's own overrun), this byte takes
// their place in the ring, before the next byte that fits: the loop then damages the line in
// which they were lost. The same byte from the wire is stored as kDamageByte.
constexpr uint8_t kLostByte = 0x02;

// Next received byte, or -1 when none. Command ports never return '!' or '?': those
// become real-time flags instead.
int16_t serial_read(Port port);
// Blocks only while the transmit ring is full (bounded by wire time: the UART always drains).
void serial_write(Port port, const uint8_t* bytes, uint16_t n);
// Called at each write to a command port and over and over while its transmit ring is full
// (never for the bus), so that a long reply does not hold everything else up; nullptr: none.
using TxWaitHook = void (*)();
void serial_set_tx_wait_hook(TxWaitHook hook);
uint16_t serial_tx_free(Port port);
uint16_t serial_rx_used(Port port);
// Real-time flags accumulated since the last call (cleared by the call).
uint8_t serial_take_realtime(Port port);
// The same flags without clearing them (for long computations that should give way).
uint8_t serial_peek_realtime(Port port);
// True when the port's receive interrupt took a line end ('\n' or '\r') since the last
// serial_clear_line_end(port) (execution context: set in the ISR, cleared by the loop). One
// byte load: the loop tests it between its stages, so a line that ends for an idle arm is
// taken within a stage rather than at the next of two reads of the port per pass.
bool serial_line_end(Port port);
void serial_clear_line_end(Port port);  // before reading the port's bytes
// Counters for diagnostics (M122).
uint32_t serial_rx_overruns(Port port);

}  // namespace board
}  // namespace redarm
