// The service's singletons, shared by the glue files (one definition in service.cpp).
#pragma once
#include <ESPAsyncWebServer.h>

#include "core/hub.h"
#include "core/settings.h"
#include "core/wifi_state.h"

namespace redarm {
namespace d1 {
namespace esp {

extern AsyncWebServer g_server;
extern AsyncWebSocket g_ws;
extern Hub g_hub;
extern Settings g_settings;
extern WifiMachine g_wifi;

extern uint32_t g_restart_at_ms;        // 0 = none; set by POST /settings

bool settings_load(Settings* s);         // false: no file or invalid (defaults kept)
bool settings_save(const Settings& s);

}  // namespace esp
}  // namespace d1
}  // namespace redarm
