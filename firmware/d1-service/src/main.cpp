// D1 mini Wi-Fi service: Arduino setup()/loop() only; the logic is in core/, the glue in esp/.
#include <Arduino.h>

#include "esp/service.h"

void setup() { redarm::d1::esp::service_setup(); }

void loop() { redarm::d1::esp::service_loop(); }
