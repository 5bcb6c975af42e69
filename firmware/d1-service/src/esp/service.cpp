// setup()/loop() glue: UART to the Mega, Wi-Fi actions, OTA, LED, and the hub's clock.
#include <Arduino.h>
#include <ArduinoOTA.h>
#include <ESP8266WiFi.h>
#include <LittleFS.h>

#include "esp/globals.h"
#include "esp/service.h"

namespace redarm {
namespace d1 {
namespace esp {
namespace {

constexpr uint8_t kLedPin = 2;  // the D1 mini's blue LED (GPIO2, D4), active low

// The Mega's UART is the D1's hardware Serial (GPIO1 TX / GPIO3 RX).
class SerialPort : public UartPort {
 public:
  size_t writable() override {
    int n = Serial.availableForWrite();
    return n > 0 ? (size_t)n : 0;
  }
  size_t write(const uint8_t* d, size_t n) override { return Serial.write(d, n); }
};

// The async server's sockets; text() returns false when the client's queue is full.
class AsyncTransport : public WsTransport {
 public:
  bool send(uint32_t id, const char* text, size_t len) override { return g_ws.text(id, text, len); }
  void close(uint32_t id, uint16_t code) override { g_ws.close(id, code); }
};

SerialPort g_serial_port;
AsyncTransport g_transport;
bool g_ota_started = false;

void start_ap(uint32_t now_ms) {
  WiFi.mode(WIFI_AP);
  // psk is validated >= 8 chars, so softAP always makes a WPA2 network, never an open one.
  bool ok = g_settings.ap_pass[0] != 0 &&
            WiFi.softAP(g_settings.ap_ssid, g_settings.ap_pass, g_settings.ap_channel, 0, kMaxClients);
  g_wifi.ap_started(ok, now_ms);
}

void start_sta() {
  WiFi.mode(WIFI_STA);
  WiFi.begin(g_settings.sta_ssid, g_settings.sta_pass[0] ? g_settings.sta_pass : nullptr);
}

}  // namespace

AsyncWebServer g_server(80);
AsyncWebSocket g_ws("/ws");
Hub g_hub(g_transport, g_serial_port);
Settings g_settings;
WifiMachine g_wifi;

void service_setup() {
  Serial.setRxBufferSize(1024);  // Wi-Fi hiccups: ~1 KB per 100 ms (esp-link #285)
  Serial.begin(115200);
  pinMode(kLedPin, OUTPUT);
  digitalWrite(kLedPin, HIGH);
  WiFi.persistent(false);  // our settings live in /settings.txt, not in the SDK's flash area
  LittleFS.begin();
  settings_defaults(&g_settings, ESP.getChipId());
  settings_load(&g_settings);
  g_hub.set_pin(g_settings.pin);
  g_wifi.begin(g_settings.sta_ssid[0] != 0, millis());
  web_begin();
  ArduinoOTA.setHostname(g_settings.ap_ssid);
  ArduinoOTA.setPassword(g_settings.ota_pass);  // validated >= 8 chars: OTA is never open
}

void service_loop() {
  uint32_t now = millis();
  uint8_t buf[128];
  int avail = Serial.available();
  while (avail > 0) {
    size_t n = (size_t)avail < sizeof buf ? (size_t)avail : sizeof buf;
    int got = Serial.read(buf, n);
    if (got <= 0) break;
    g_hub.on_mega_bytes(buf, (size_t)got, now);
    avail -= got;
  }
  switch (g_wifi.tick(now, WiFi.status() == WL_CONNECTED)) {
    case WifiMachine::kStartSta: start_sta(); break;
    case WifiMachine::kStartAp:
    case WifiMachine::kRetryAp: start_ap(now); break;
    case WifiMachine::kNothing: break;
  }
  g_wifi.set_clients(g_hub.clients());
  g_hub.set_wifi_up(g_wifi.up(), now);
  g_hub.tick(now);
  digitalWrite(kLedPin, g_wifi.led_on(now) ? LOW : HIGH);
  g_ws.cleanupClients(kMaxClients + 1);  // the hub refuses the extra one with bye full
  if (g_wifi.up() && !g_ota_started) {
    ArduinoOTA.begin(true);  // once an interface is up (mDNS needs one)
    g_ota_started = true;
  }
  if (g_ota_started) ArduinoOTA.handle();
  if (g_restart_at_ms && (int32_t)(now - g_restart_at_ms) >= 0) ESP.restart();
}

}  // namespace esp
}  // namespace d1
}  // namespace redarm
