// Arduino entry points of the Mega 2560 kernel (the board glue lives in board/avr/).
#include <Arduino.h>

#include "app/kernel.h"

void setup() { redarm::app::begin(); }

void loop() { redarm::app::step(); }
