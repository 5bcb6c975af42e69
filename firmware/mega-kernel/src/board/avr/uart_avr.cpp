// Interrupt-driven UART0/1/2 with our own rings (the core's HardwareSerial is not linked):
// the command ports' receive interrupts pick out the real-time bytes before buffering them.
#include <avr/interrupt.h>
#include <avr/io.h>

#include "board/serial.h"
#include "protocol/emergency_scan.h"

namespace redarm {
namespace board {
namespace {

// Ring sizes: powers of two. Command ports: 256 bytes each way (about 22 ms of line at
// 115200, so a loop pass of a few ms never loses input); the bus carries short packets.
template <uint16_t N>
struct Ring {
  static_assert((N & (N - 1)) == 0 && N <= 256, "power of two, at most 256");
  volatile uint8_t buf[N];
  // One-byte indices: read and written atomically by the loop and the ISR.
  volatile uint8_t head;  // written by the producer
  volatile uint8_t tail;  // written by the consumer
  uint16_t used() const { return (uint8_t)(head - tail) & (N - 1); }
  uint16_t free_space() const { return (N - 1) - used(); }
};

struct PortState {
  volatile uint8_t realtime;
  volatile bool strict;       // numbered-line mode: real-time bytes only between lines
  volatile bool at_boundary;  // the last byte ended a line
  volatile bool lost;         // bytes were lost since the last one stored: kLostByte owed
  volatile uint32_t overruns;
  proto::EmergencyScan scan;  // ISR only
};

Ring<256> rx_usb, tx_usb, rx_wifi, tx_wifi;
Ring<64> rx_bus, tx_bus;
PortState state[3];
// One byte per command port, so the ISR's set and the loop's clear are single stores.
volatile uint8_t line_end[kCommandPorts];

template <uint16_t N>
inline void ring_put(Ring<N>& r, uint8_t c) {
  r.buf[r.head] = c;
  r.head = (uint8_t)((r.head + 1) & (N - 1));
}

// Execution context: ISR. A byte that finds the ring full is lost and counted; the next byte
// that fits goes in behind a kLostByte, which marks the loss where it happened. A flag read
// by the loop marked the line it happened to be reading, up to 255 bytes earlier: an intact
// line got error:25 and the damaged one ran.
template <uint16_t N>
inline void rx_push(Ring<N>& r, PortState& s, uint8_t c) {
  if (c == kLostByte) c = kDamageByte;  // from the wire: a bad character, not a loss
  if (r.free_space() < (s.lost ? 2 : 1)) {
    s.lost = true;
    s.overruns = s.overruns + 1;
    return;
  }
  if (s.lost) {
    ring_put(r, kLostByte);
    s.lost = false;
  }
  ring_put(r, c);
}

// Execution context: ISR. Real-time bytes never enter the ring, so they act even when it is full.
template <uint16_t N>
inline void rx_command(Ring<N>& r, PortState& s, volatile uint8_t& ended, uint8_t c) {
  if (c == '!' || c == '?') {
    if (s.strict && !s.at_boundary) {
      s.scan.feed(kDamageByte);
      rx_push(r, s, kDamageByte);
      return;
    }
    s.realtime |= c == '!' ? kRtStop : kRtStatus;
    return;
  }
  s.at_boundary = (c == '\n' || c == '\r');
  if (s.at_boundary) ended = 1;
  // Even when the ring is full: the stop does not wait for room, nor does it need the line.
  if (s.scan.feed(c)) s.realtime |= kRtEmergency;
  rx_push(r, s, c);
}

template <uint16_t N>
inline int16_t ring_pop(Ring<N>& r) {
  if (r.head == r.tail) return -1;
  uint8_t c = r.buf[r.tail];
  r.tail = (uint8_t)((r.tail + 1) & (N - 1));
  return c;
}

TxWaitHook tx_wait_hook = nullptr;

template <uint16_t N>
void ring_write(Ring<N>& r, volatile uint8_t& ucsrb, uint8_t udrie, const uint8_t* bytes,
                uint16_t n, bool command_port) {
  for (uint16_t i = 0; i < n; ++i) {
    uint8_t next = (uint8_t)((r.head + 1) & (N - 1));
    while (next == r.tail) {
      // Full: the data-register-empty interrupt drains it; if interrupts are off, wait here.
      if (!(SREG & 0x80)) return;
      if (command_port && tx_wait_hook) tx_wait_hook();
    }
    r.buf[r.head] = bytes[i];
    r.head = next;
    ucsrb |= udrie;
  }
}

template <uint16_t N>
inline void tx_isr(Ring<N>& r, volatile uint8_t& udr, volatile uint8_t& ucsrb, uint8_t udrie) {
  if (r.head == r.tail) {
    ucsrb &= (uint8_t)~udrie;
    return;
  }
  udr = r.buf[r.tail];
  r.tail = (uint8_t)((r.tail + 1) & (N - 1));
}

uint16_t ubrr_for(uint32_t baud) {
  // Double speed (U2X), rounded: 115200 -> 16 -> 117647 baud, as the Arduino core does.
  return (uint16_t)((F_CPU / 4 / baud - 1) / 2);
}

}  // namespace

void serial_begin(Port port, uint32_t baud) {
  state[port].at_boundary = true;
  uint16_t ubrr = ubrr_for(baud);
  const uint8_t b = (1 << RXEN0) | (1 << TXEN0) | (1 << RXCIE0);
  switch (port) {
    case kPortUsb:
      UCSR0A = 1 << U2X0; UBRR0H = ubrr >> 8; UBRR0L = ubrr & 0xFF;
      UCSR0C = 0x06; UCSR0B = b; break;
    case kPortWifi:
      UCSR2A = 1 << U2X2; UBRR2H = ubrr >> 8; UBRR2L = ubrr & 0xFF;
      UCSR2C = 0x06; UCSR2B = b; break;
    case kPortBus:
      UCSR1A = 1 << U2X1; UBRR1H = ubrr >> 8; UBRR1L = ubrr & 0xFF;
      UCSR1C = 0x06; UCSR1B = b; break;
  }
}

int16_t serial_read(Port port) {
  switch (port) {
    case kPortUsb: return ring_pop(rx_usb);
    case kPortWifi: return ring_pop(rx_wifi);
    default: return ring_pop(rx_bus);
  }
}

void serial_write(Port port, const uint8_t* bytes, uint16_t n) {
  if (port != kPortBus && tx_wait_hook) tx_wait_hook();  // between a report's pieces too
  switch (port) {
    case kPortUsb: ring_write(tx_usb, UCSR0B, 1 << UDRIE0, bytes, n, true); break;
    case kPortWifi: ring_write(tx_wifi, UCSR2B, 1 << UDRIE2, bytes, n, true); break;
    default: ring_write(tx_bus, UCSR1B, 1 << UDRIE1, bytes, n, false); break;
  }
}

void serial_set_tx_wait_hook(TxWaitHook hook) { tx_wait_hook = hook; }

uint16_t serial_tx_free(Port port) {
  switch (port) {
    case kPortUsb: return tx_usb.free_space();
    case kPortWifi: return tx_wifi.free_space();
    default: return tx_bus.free_space();
  }
}

uint16_t serial_rx_used(Port port) {
  switch (port) {
    case kPortUsb: return rx_usb.used();
    case kPortWifi: return rx_wifi.used();
    default: return rx_bus.used();
  }
}

void serial_set_strict_realtime(Port port, bool strict) {
  state[port].strict = strict;
  if (!strict) state[port].at_boundary = true;
}

uint8_t serial_peek_realtime(Port port) { return state[port].realtime; }  // one byte: atomic
bool serial_line_end(Port port) { return line_end[port] != 0; }
void serial_clear_line_end(Port port) { line_end[port] = 0; }

uint8_t serial_take_realtime(Port port) {
  uint8_t sreg = SREG;
  cli();
  uint8_t r = state[port].realtime;
  state[port].realtime = 0;
  SREG = sreg;
  return r;
}

uint32_t serial_rx_overruns(Port port) {
  uint8_t sreg = SREG;
  cli();
  uint32_t r = state[port].overruns;
  SREG = sreg;
  return r;
}

}  // namespace board
}  // namespace redarm

using namespace redarm::board;

// The UART's own overrun (DOR): a byte before this one was lost in the hardware.
ISR(USART0_RX_vect) {
  uint8_t err = UCSR0A & ((1 << FE0) | (1 << DOR0));
  uint8_t c = UDR0;
  if (err & (1 << DOR0)) state[kPortUsb].lost = true;
  rx_command(rx_usb, state[kPortUsb], line_end[kPortUsb], c);
}
ISR(USART2_RX_vect) {
  uint8_t err = UCSR2A & ((1 << FE2) | (1 << DOR2));
  uint8_t c = UDR2;
  if (err & (1 << DOR2)) state[kPortWifi].lost = true;
  rx_command(rx_wifi, state[kPortWifi], line_end[kPortWifi], c);
}
// The bus has no lines to mark: a lost byte shows as a bad packet (checksum, length).
ISR(USART1_RX_vect) {
  uint8_t c = UDR1;
  if (rx_bus.free_space() == 0) {
    state[kPortBus].overruns = state[kPortBus].overruns + 1;
    return;
  }
  ring_put(rx_bus, c);
}
ISR(USART0_UDRE_vect) { tx_isr(tx_usb, UDR0, UCSR0B, 1 << UDRIE0); }
ISR(USART2_UDRE_vect) { tx_isr(tx_wifi, UDR2, UCSR2B, 1 << UDRIE2); }
ISR(USART1_UDRE_vect) { tx_isr(tx_bus, UDR1, UCSR1B, 1 << UDRIE1); }
