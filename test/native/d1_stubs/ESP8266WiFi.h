// Compile-check stub: ESP8266WiFi (esp8266/Arduino f946290, libraries/ESP8266WiFi/src:
// ESP8266WiFiAP.h softAP, ESP8266WiFiSTA.h begin/status, ESP8266WiFiGeneric.h mode/persistent).
#pragma once
#include "Arduino.h"

typedef enum WiFiMode { WIFI_OFF = 0, WIFI_STA = 1, WIFI_AP = 2, WIFI_AP_STA = 3 } WiFiMode_t;
typedef enum { WL_IDLE_STATUS = 0, WL_NO_SSID_AVAIL = 1, WL_CONNECTED = 3, WL_DISCONNECTED = 6 } wl_status_t;

class ESP8266WiFiClass {
 public:
  bool softAP(const char* ssid, const char* psk = NULL, int channel = 1, int ssid_hidden = 0,
              int max_connection = 4, int beacon_interval = 100);
  uint8_t softAPgetStationNum();
  wl_status_t begin(const char* ssid, const char* passphrase = NULL, int32_t channel = 0,
                    const uint8_t* bssid = NULL, bool connect = true);
  wl_status_t status();
  bool mode(WiFiMode_t);
  static void persistent(bool persistent);
};
extern ESP8266WiFiClass WiFi;
