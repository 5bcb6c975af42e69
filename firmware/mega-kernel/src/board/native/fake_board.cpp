// The native board: the seam's functions over plain memory, driven by the tests.
#include "board/native/fake_board.h"

#include <string.h>

#include "board/clock.h"
#include "board/eeprom.h"
#include "board/system.h"
#include "protocol/emergency_scan.h"

namespace redarm {
namespace {

constexpr uint16_t kRing = 256;
constexpr uint32_t kTxKeep = 65536;

struct FakePort {
  uint8_t rx[kRing];
  uint16_t head, tail;
  uint8_t realtime;
  bool strict;
  bool at_boundary;
  bool lost;  // bytes lost since the last one stored: kLostByte owed
  bool line_end;
  uint32_t overruns;
  proto::EmergencyScan scan;
  char txbuf[kTxKeep + 1];
  uint32_t txlen;
  uint32_t txpos;  // tx_pop position
};

FakePort ports[3];
uint32_t now_us;
uint8_t eeprom_mem[board::kEepromSize];
uint32_t eeprom_byte_writes, eeprom_waited_writes;
bool eeprom_is_ready = true;
uint32_t eeprom_write_us, eeprom_busy_until_us;  // the chip's write time, when set
bool led_state[board::kLedCount];
uint16_t pwm_width[2];
bool wdt_on;

void put(FakePort& p, uint8_t c) {
  p.rx[p.head] = c;
  p.head = (uint16_t)((p.head + 1) % kRing);
}

// As the AVR's ISR: a lost byte is counted, and on a command port marked (kLostByte) before
// the next byte that fits.
void push(FakePort& p, uint8_t c, bool command_port) {
  if (command_port && c == board::kLostByte) c = board::kDamageByte;
  const uint16_t used = (uint16_t)((p.head + kRing - p.tail) % kRing);
  if (kRing - 1 - used < (p.lost ? 2 : 1)) {
    p.lost = true;
    ++p.overruns;
    return;
  }
  if (p.lost && command_port) {
    put(p, board::kLostByte);
    p.lost = false;
  }
  put(p, c);
}

}  // namespace

namespace fake {

void reset_all() {
  memset(ports, 0, sizeof(ports));
  for (FakePort& p : ports) p.at_boundary = true;
  now_us = 0;
  memset(eeprom_mem, 0xFF, sizeof(eeprom_mem));
  eeprom_byte_writes = eeprom_waited_writes = 0;
  eeprom_is_ready = true;
  eeprom_write_us = eeprom_busy_until_us = 0;
  memset(led_state, 0, sizeof(led_state));
  memset(pwm_width, 0, sizeof(pwm_width));
  wdt_on = false;
}

uint16_t inject(board::Port port, const char* bytes, uint16_t n) {
  FakePort& p = ports[port];
  uint16_t fitted = 0;
  for (uint16_t i = 0; i < n; ++i) {
    uint8_t c = (uint8_t)bytes[i];
    if (port != board::kPortBus && (c == '!' || c == '?')) {
      if (p.strict && !p.at_boundary) {
        p.scan.feed(board::kDamageByte);
        push(p, board::kDamageByte, true);
      } else {
        p.realtime |= c == '!' ? board::kRtStop : board::kRtStatus;
      }
    } else {
      if (port != board::kPortBus) p.at_boundary = (c == '\n' || c == '\r');
      if (port != board::kPortBus && p.at_boundary) p.line_end = true;
      if (port != board::kPortBus && p.scan.feed(c)) p.realtime |= board::kRtEmergency;
      uint32_t before = p.overruns;
      push(p, c, port != board::kPortBus);
      if (p.overruns == before) ++fitted;
    }
  }
  return fitted;
}

uint16_t inject(board::Port port, const char* text) {
  return inject(port, text, (uint16_t)strlen(text));
}

const char* tx(board::Port port) {
  ports[port].txbuf[ports[port].txlen] = 0;
  return ports[port].txbuf;
}
uint32_t tx_len(board::Port port) { return ports[port].txlen; }
void tx_clear(board::Port port) { ports[port].txlen = ports[port].txpos = 0; }

int16_t tx_pop(board::Port port) {
  FakePort& p = ports[port];
  if (p.txpos >= p.txlen) {
    p.txlen = p.txpos = 0;
    return -1;
  }
  return (uint8_t)p.txbuf[p.txpos++];
}

void set_micros(uint32_t us) { now_us = us; }
void advance_us(uint32_t us) { now_us += us; }
uint8_t* eeprom() { return eeprom_mem; }
uint32_t eeprom_writes() { return eeprom_byte_writes; }
uint32_t eeprom_writes_while_busy() { return eeprom_waited_writes; }
void set_eeprom_ready(bool ready) { eeprom_is_ready = ready; }
void set_eeprom_write_us(uint32_t us) { eeprom_write_us = us; }
bool led(board::Led l) { return led_state[l]; }
uint16_t pwm_us(board::PwmChannel ch) { return pwm_width[ch]; }
bool watchdog_running() { return wdt_on; }

}  // namespace fake

namespace board {

void serial_begin(Port, uint32_t) {}
void serial_set_strict_realtime(Port port, bool strict) {
  ports[port].strict = strict;
  if (!strict) ports[port].at_boundary = true;
}

int16_t serial_read(Port port) {
  FakePort& p = ports[port];
  if (p.head == p.tail) return -1;
  uint8_t c = p.rx[p.tail];
  p.tail = (uint16_t)((p.tail + 1) % kRing);
  return c;
}

void serial_write(Port port, const uint8_t* bytes, uint16_t n) {
  FakePort& p = ports[port];
  for (uint16_t i = 0; i < n; ++i) {
    if (p.txlen < kTxKeep) p.txbuf[p.txlen++] = (char)bytes[i];
  }
}

uint16_t serial_tx_free(Port) { return 255; }
void serial_set_tx_wait_hook(TxWaitHook) {}  // the fake's transmit side is never full
uint16_t serial_rx_used(Port port) {
  return (uint16_t)((ports[port].head + kRing - ports[port].tail) % kRing);
}
uint8_t serial_peek_realtime(Port port) { return ports[port].realtime; }
bool serial_line_end(Port port) { return ports[port].line_end; }
void serial_clear_line_end(Port port) { ports[port].line_end = false; }
uint8_t serial_take_realtime(Port port) {
  uint8_t r = ports[port].realtime;
  ports[port].realtime = 0;
  return r;
}
uint32_t serial_rx_overruns(Port port) { return ports[port].overruns; }

uint32_t micros_now() { return now_us; }
uint32_t millis_now() { return now_us / 1000; }

void eeprom_read(uint16_t addr, void* out, uint16_t n) {
  if (addr >= kEepromSize) return;
  if (n > kEepromSize - addr) n = (uint16_t)(kEepromSize - addr);
  memcpy(out, eeprom_mem + addr, n);
}
void eeprom_update(uint16_t addr, const void* data, uint16_t n) {
  if (addr >= kEepromSize) return;
  if (n > kEepromSize - addr) n = (uint16_t)(kEepromSize - addr);
  const uint8_t* p = (const uint8_t*)data;
  for (uint16_t i = 0; i < n; ++i) {
    if (eeprom_mem[addr + i] == p[i]) continue;
    eeprom_mem[addr + i] = p[i];
    ++eeprom_byte_writes;
    if (!eeprom_ready()) {
      ++eeprom_waited_writes;  // the AVR waits here for the previous write to finish
      if (eeprom_write_us) now_us = eeprom_busy_until_us;
    }
    if (eeprom_write_us) eeprom_busy_until_us = now_us + eeprom_write_us;
  }
}
bool eeprom_ready() {
  if (!eeprom_is_ready) return false;
  if (!eeprom_write_us || (int32_t)(now_us - eeprom_busy_until_us) >= 0) return true;
  ++now_us;  // asking takes time too, so a loop that polls this one reaches the end of a write
  return false;
}

void pwm_begin() {}
void pwm_set_us(PwmChannel ch, uint16_t us) { pwm_width[ch] = us > 2600 ? 2600 : us; }
uint16_t pwm_get_us(PwmChannel ch) { return pwm_width[ch]; }

void leds_begin() { memset(led_state, 0, sizeof(led_state)); }
void led_set(Led l, bool on) { led_state[l] = on; }
bool led_get(Led l) { return led_state[l]; }

ResetCause reset_cause() { return kResetPower; }
void watchdog_begin() { wdt_on = true; }
void watchdog_kick() {}
uint16_t stack_never_used() { return 0; }
uint16_t ram_free_now() { return 0; }
uint16_t ram_static() { return 0; }

}  // namespace board
}  // namespace redarm
