// UART0 text output and the end of a run for the small ATmega2560 programs that simavr runs
// (benchmarks and checks; the kernel has its own driver).
#pragma once

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdlib.h>

namespace avr_uart {

inline void init() {
  UBRR0 = 16;  // 115200 at 16 MHz with U2X
  UCSR0A = 1 << U2X0;
  UCSR0B = 1 << TXEN0;
  UCSR0C = 3 << UCSZ00;
}

inline void put(char c) {
  while (!(UCSR0A & (1 << UDRE0))) {
  }
  UDR0 = c;
}

inline void print(const char* s) {
  while (*s) put(*s++);
}

inline void print_num(int32_t v) {
  char buf[12];
  ltoa(v, buf, 10);
  print(buf);
}

inline void print_u32(uint32_t v) {
  char buf[12];
  ultoa(v, buf, 10);
  print(buf);
}

// Waits for the last byte to leave, then sleeps with interrupts off: simavr ends the run.
inline void finish() {
  while (!(UCSR0A & (1 << TXC0))) {
  }
  cli();
  sleep_cpu();
}

}  // namespace avr_uart
