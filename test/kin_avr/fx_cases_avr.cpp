// The fixed-point cases on the ATmega2560 (simavr): prints their hashes on UART0.
#include "../bench/avr_uart.h"
#include "fx_cases.h"

int main() {
  using avr_uart::print;
  using avr_uart::print_u32;
  avr_uart::init();
  const fxcases::Hashes h = fxcases::run();
  print("fx hashes ");
  print_u32(h.trig);
  avr_uart::put(' ');
  print_u32(h.atan_sqrt);
  avr_uart::put(' ');
  print_u32(h.two_link);
  avr_uart::put(' ');
  print_u32(h.ik);
  avr_uart::put(' ');
  print_u32(h.dense);
  avr_uart::put(' ');
  print_u32(h.samples);
  print(" over ");
  print_u32(h.ik_cases);
  print(" fast-path IK cases\n");
  print("fx hashes, evaluate: ");
  print_u32(fxcases::eval_hash());
  print("\nfx hashes, dense atan2: ");
  print_u32(fxcases::dense_atan_hash());
  print("\n");
  print("fx hashes, polish: ");
  print_u32(fxcases::polish_hash());
  print("\n");
  print("fx hashes, setup: ");
  print_u32(fxcases::setup_hash());
  print("\n");
  avr_uart::finish();
  return 0;
}
