// Compile-check stub: ArduinoOTA (esp8266/Arduino f946290, libraries/ArduinoOTA/ArduinoOTA.h).
#pragma once
#include "Arduino.h"

class ArduinoOTAClass {
 public:
  void setHostname(const char* hostname);
  void setPassword(const char* password);
  void begin(bool useMDNS = true);
  void handle();
};
extern ArduinoOTAClass ArduinoOTA;
