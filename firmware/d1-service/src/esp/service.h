// The ESP8266 glue: Wi-Fi, HTTP, WebSocket, OTA and the Mega's UART around the portable core.
#pragma once

namespace redarm {
namespace d1 {
namespace esp {

void service_setup();
void service_loop();

// esp/web.cpp: HTTP routes (the UI from LittleFS, the fallback page, POST /settings) and /ws.
void web_begin();
}  // namespace esp
}  // namespace d1
}  // namespace redarm
