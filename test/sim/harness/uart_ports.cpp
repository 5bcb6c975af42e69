// The MCU's UARTs as ptys (USB, Wi-Fi) or as the servo bus, with input paced at the baud rate.
#include <errno.h>
#include <fcntl.h>
#include <pty.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include <avr_uart.h>

#include "sim.h"

namespace vr {

void bus_on_tx(Sim& s, uint8_t byte);

static avr_uart_t* find_uart(avr_t* avr, char name) {
  // simavr keeps the UART's bit time in its own struct; we reach it to correct the frame length
  for (avr_io_t* io = avr->io_port; io; io = io->next) {
    if (io->kind && strcmp(io->kind, "uart") == 0) {
      avr_uart_t* u = (avr_uart_t*)io;
      if (u->name == name) return u;
    }
  }
  return nullptr;
}

// Cycles of one frame as the firmware configured it: start + data + parity + stop bits.
uint32_t uart_byte_cycles(const Sim& s, const UartPort& p) {
  const uint8_t* d = s.avr->data;
  uint8_t a = d[p.reg_base], b = d[p.reg_base + 1], c = d[p.reg_base + 2];
  uint32_t ubrr = d[p.reg_base + 4] | ((d[p.reg_base + 5] & 0x0F) << 8);
  uint32_t bit_cycles = (ubrr + 1) * ((a & 0x02) ? 8 : 16);
  static const int kDataBits[8] = {5, 6, 7, 8, 8, 8, 8, 9};
  int data_bits = kDataBits[((c >> 1) & 3) | (b & 0x04)];
  int parity = ((c >> 4) & 3) ? 1 : 0;
  int stop = (c & 0x08) ? 2 : 1;
  return bit_cycles * (1 + data_bits + parity + stop);
}

static void on_output(struct avr_irq_t*, uint32_t value, void* param) {
  UartPort& p = *(UartPort*)param;
  uint8_t byte = (uint8_t)value;
  p.tx_bytes++;
  trace_uart(p.label, "tx", byte);
  if (&p == &g_sim.bus) {
    bus_on_tx(g_sim, byte);
    return;
  }
  if (!p.tx_ring) return;
  if (p.tx_head - p.tx_tail == UartPort::kTxRing) {
    p.tx_tail++;  // nobody is reading the pty: keep the newest output, not the oldest
    if (p.tx_dropped++ == 0) log_line("%s pty: nobody reads it, dropping its oldest output", p.label);
  }
  p.tx_ring[p.tx_head++ % UartPort::kTxRing] = byte;
}

static void on_xoff(struct avr_irq_t*, uint32_t value, void* param) {
  ((UartPort*)param)->xoff = value != 0;
}
static void on_xon(struct avr_irq_t*, uint32_t value, void* param) {
  if (value) ((UartPort*)param)->xoff = false;
}

bool uart_setup(Sim& s, UartPort& p, bool with_pty, char* err, int errlen) {
  avr_t* avr = s.avr;
  uint32_t flags = 0;
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS(p.name), &flags);
  flags &= ~(AVR_UART_FLAG_POLL_SLEEP | AVR_UART_FLAG_STDIO);  // no usleep on polls, no console
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS(p.name), &flags);
  p.irq_input = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(p.name), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(p.name), UART_IRQ_OUTPUT),
                          on_output, &p);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(p.name), UART_IRQ_OUT_XOFF),
                          on_xoff, &p);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(p.name), UART_IRQ_OUT_XON),
                          on_xon, &p);
  if (!with_pty) return true;
  p.tx_ring = (uint8_t*)malloc(UartPort::kTxRing);
  if (openpty(&p.master_fd, &p.slave_fd, p.pty_path, nullptr, nullptr) != 0) {
    snprintf(err, errlen, "openpty for %s failed: %s", p.label, strerror(errno));
    return false;
  }
  struct termios t;
  tcgetattr(p.slave_fd, &t);
  cfmakeraw(&t);  // no echo, no line editing: bytes pass as they are
  cfsetspeed(&t, B115200);
  tcsetattr(p.slave_fd, TCSANOW, &t);
  fcntl(p.master_fd, F_SETFL, fcntl(p.master_fd, F_GETFL) | O_NONBLOCK);
  fcntl(p.master_fd, F_SETFD, FD_CLOEXEC);
  fcntl(p.slave_fd, F_SETFD, FD_CLOEXEC);
  return true;
}

void uart_after_reset(Sim& s, UartPort& p) {
  p.xoff = false;  // simavr emptied its FIFO; the receiver is off until the firmware enables it
  p.next_rx_cycle = s.avr->cycle;
}

void uart_tick(Sim& s, UartPort& p) {
  avr_t* avr = s.avr;
  uint32_t frame = uart_byte_cycles(s, p);
  static avr_uart_t* cache[3];
  avr_uart_t*& u = cache[p.name - '0'];
  if (!u) u = find_uart(avr, p.name);
  // simavr 1.6 always counts a parity bit (11 bits for 8N1): give it the true frame length
  if (u && u->cycles_per_byte != frame) u->cycles_per_byte = frame;
  if (ring_count(p) == 0 || avr->cycle < p.next_rx_cycle) return;
  bool rx_enabled = avr->data[p.reg_base + 1] & 0x10;
  if (!rx_enabled || p.xoff) return;  // hold the byte: nothing is dropped
  uint8_t byte = p.rx_ring[p.rx_tail++ % sizeof(p.rx_ring)];
  p.rx_bytes++;
  trace_uart(p.label, "rx", byte);
  // the stop bit ends one frame after the previous one started, or now after an idle gap
  uint64_t start = p.next_rx_cycle + frame > avr->cycle ? p.next_rx_cycle : avr->cycle;
  p.next_rx_cycle = start + frame;
  avr_raise_irq(p.irq_input, byte);
}

void uart_push_from_model(UartPort& p, const uint8_t* bytes, int n) {
  for (int i = 0; i < n && ring_space(p) > 0; i++) ring_push(p, bytes[i]);
}

void uart_host_io(Sim& s, UartPort& p) {
  if (p.master_fd < 0) return;
  uint8_t buf[4096];
  uint32_t space = ring_space(p);
  if (space > sizeof(buf)) space = sizeof(buf);
  if (space > 0) {
    ssize_t n = read(p.master_fd, buf, space);
    for (ssize_t i = 0; i < n; i++) ring_push(p, buf[i]);
  }
  while (p.tx_head != p.tx_tail) {
    uint32_t at = p.tx_tail % UartPort::kTxRing;
    uint32_t run = p.tx_head - p.tx_tail;
    if (run > UartPort::kTxRing - at) run = UartPort::kTxRing - at;  // up to the ring's end
    ssize_t n = write(p.master_fd, p.tx_ring + at, run);
    if (n <= 0) break;  // the pty is full: the rest waits for the reader
    p.tx_tail += (uint32_t)n;
  }
}

}  // namespace vr
