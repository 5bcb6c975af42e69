// The fixed-point cases natively: prints their hashes (compared with the AVR's by the Makefile).
#include <stdio.h>

#include "fx_cases.h"

int main() {
  const fxcases::Hashes h = fxcases::run();
  printf("fx hashes %lu %lu %lu %lu %lu %lu over %u fast-path IK cases\n", (unsigned long)h.trig,
         (unsigned long)h.atan_sqrt, (unsigned long)h.two_link, (unsigned long)h.ik, (unsigned long)h.dense, (unsigned long)h.samples, h.ik_cases);
  printf("fx hashes, evaluate: %lu\n", (unsigned long)fxcases::eval_hash());
  printf("fx hashes, dense atan2: %lu\n", (unsigned long)fxcases::dense_atan_hash());
  printf("fx hashes, polish: %lu\n", (unsigned long)fxcases::polish_hash());
  printf("fx hashes, setup: %lu\n", (unsigned long)fxcases::setup_hash());
  return 0;
}
