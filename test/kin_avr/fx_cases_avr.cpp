// The fixed-point cases on the ATmega2560 (simavr): prints their hashes on UART0.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdlib.h>

#include "fx_cases.h"

namespace {

void put(char c) {
  while (!(UCSR0A & (1 << UDRE0))) {
  }
  UDR0 = c;
}

void print(const char* s) {
  while (*s) put(*s++);
}

void print_u32(uint32_t v) {
  char buf[12];
  ultoa(v, buf, 10);
  print(buf);
}

}  // namespace

int main() {
  UBRR0 = 16;
  UCSR0A = 1 << U2X0;
  UCSR0B = 1 << TXEN0;
  UCSR0C = 3 << UCSZ00;
  const fxcases::Hashes h = fxcases::run();
  print("fx hashes ");
  print_u32(h.trig);
  put(' ');
  print_u32(h.atan_sqrt);
  put(' ');
  print_u32(h.two_link);
  put(' ');
  print_u32(h.ik);
  print(" over ");
  print_u32(h.ik_cases);
  print(" fast-path IK cases\n");
  while (!(UCSR0A & (1 << TXC0))) {
  }
  cli();
  sleep_cpu();  // simavr ends the run
  return 0;
}
