// The page served when LittleFS holds no web UI (uploadfs not run yet): says how to fix it.
#pragma once
#include <Arduino.h>

namespace redarm {
namespace d1 {
namespace esp {

static const char kFallbackPage[] PROGMEM =
    "<!doctype html><meta charset=utf-8><meta name=viewport content='width=device-width'>"
    "<title>redarm</title><body style='font:16px sans-serif;max-width:36em;margin:2em auto'>"
    "<h1>redarm D1 service</h1><p>The web UI is not on this board's file system yet. From the "
    "repository run <code>make d1-data</code> and <code>pio run -e d1_mini -t uploadfs</code>.</p>"
    "<p>The WebSocket <code>/ws</code> works already. To stop the arm:</p>"
    "<button id=s style='font-size:2em;background:#c00;color:#fff'>STOP</button> <span id=m></span>"
    "<script>var w=new WebSocket('ws://'+location.host+'/ws');w.onopen=function(){m.textContent='connected'};"
    "w.onclose=function(){m.textContent='disconnected'};s.onclick=function(){w.send('!')};</script>";

}  // namespace esp
}  // namespace d1
}  // namespace redarm
