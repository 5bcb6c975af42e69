// HTTP on port 80 (the UI from LittleFS, a fallback page, POST /settings) and the /ws events.
#include <Arduino.h>
#include <LittleFS.h>

#include "esp/fallback_page.h"
#include "esp/globals.h"
#include "esp/service.h"

namespace redarm {
namespace d1 {
namespace esp {
namespace {

void on_ws_event(AsyncWebSocket* server, AsyncWebSocketClient* client, AwsEventType type, void* arg,
                 uint8_t* data, size_t len) {
  uint32_t now = millis();
  switch (type) {
    case WS_EVT_CONNECT:
      client->setCloseClientOnQueueFull(false);  // the hub decides: drop lines, evict stalled
      g_hub.on_connect(client->id(), now);
      break;
    case WS_EVT_DISCONNECT:
      g_hub.on_disconnect(client->id(), now);
      break;
    case WS_EVT_DATA: {
      AwsFrameInfo* info = (AwsFrameInfo*)arg;
      bool whole = info->final && info->index == 0 && info->len == len && info->num == 0;
      bool binary = info->message_opcode == WS_BINARY;
      if (!whole) {
        // Pieces: report the message once, at its first piece; a line never needs more.
        if (info->index == 0 && info->num == 0)
          g_hub.on_partial(client->id(), binary, (const char*)data, len, info->len, now);
      } else if (binary) {
        g_hub.on_binary(client->id(), now);
      } else {
        g_hub.on_text(client->id(), (const char*)data, len, now);
      }
      break;
    }
    case WS_EVT_PONG:
    case WS_EVT_PING:
    case WS_EVT_ERROR:
      break;
  }
}

// POST /settings: form fields admin (the current OTA password) and any settings keys.
void on_settings(AsyncWebServerRequest* request) {
  const AsyncWebParameter* admin = request->getParam("admin", true);
  if (!admin || strcmp(admin->value().c_str(), g_settings.ota_pass) != 0) {
    request->send(403, "text/plain", "wrong admin password (the OTA password)\n");
    return;
  }
  static const char* const kKeys[] = {"ap_ssid", "ap_pass", "ota_pass", "sta_ssid", "sta_pass", "pin", "ap_channel"};
  Settings next = g_settings;
  for (const char* key : kKeys) {
    const AsyncWebParameter* p = request->getParam(key, true);
    if (!p) continue;
    SettingsError err = settings_set(&next, key, p->value().c_str());
    if (err != SettingsError::kOk) {
      request->send(400, "text/plain", settings_error_text(err));
      return;
    }
  }
  SettingsError err = settings_validate(next);
  if (err != SettingsError::kOk) {
    request->send(400, "text/plain", settings_error_text(err));
    return;
  }
  if (!settings_save(next)) {
    request->send(500, "text/plain", "could not write /settings.txt\n");
    return;
  }
  g_restart_at_ms = millis() + 1000;  // after the reply went out; never from this callback
  request->send(200, "text/plain", "saved; restarting with the new settings\n");
}

}  // namespace

uint32_t g_restart_at_ms = 0;

void web_begin() {
  g_ws.onEvent(on_ws_event);
  g_server.addHandler(&g_ws);
  g_server.on("/settings", HTTP_POST, on_settings);
  if (!LittleFS.exists("/index.html.gz") && !LittleFS.exists("/index.html")) {
    g_server.on("/", HTTP_GET, [](AsyncWebServerRequest* request) {
      AsyncWebServerResponse* r = request->beginResponse_P(200, "text/html", kFallbackPage);
      r->addHeader("Cache-Control", "no-store");
      request->send(r);
    });
  }
  // index.html.gz etc.: the handler sends Content-Encoding: gzip, an ETag from the gzip CRC
  // and answers If-None-Match with 304; no-cache makes a reload revalidate in one round trip.
  g_server.serveStatic("/", LittleFS, "/").setDefaultFile("index.html").setCacheControl("no-cache");
  g_server.onNotFound([](AsyncWebServerRequest* request) { request->send(404, "text/plain", "not found\n"); });
  g_server.begin();
}

}  // namespace esp
}  // namespace d1
}  // namespace redarm
