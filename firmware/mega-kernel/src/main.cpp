// Arduino entry points of the Mega 2560 kernel (the board glue lives in board/avr/).
#include <Arduino.h>

void setup() {
  Serial.begin(115200);
  Serial.println(F("redarm kernel (placeholder until the kernel issue lands)"));
}

void loop() {}
