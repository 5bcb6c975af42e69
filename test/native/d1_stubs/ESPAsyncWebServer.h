// Compile-check stub: ESP32Async/ESPAsyncWebServer 3.12.0 (d009eff), src/ESPAsyncWebServer.h,
// src/AsyncWebSocket.h, src/WebHandlerImpl.h: only the declarations our glue uses, with the
// real signatures (default arguments included).
#pragma once
#include <functional>

#include "Arduino.h"
#include "LittleFS.h"

namespace AsyncWebRequestMethod {
enum AsyncWebRequestMethodType : uint32_t { HTTP_GET = 1u << 1, HTTP_POST = 1u << 3 };
}
typedef AsyncWebRequestMethod::AsyncWebRequestMethodType WebRequestMethod;
class WebRequestMethodComposite {
 public:
  constexpr WebRequestMethodComposite(WebRequestMethod m) : mask(static_cast<uint32_t>(m)) {}
  uint32_t mask;
};
using namespace AsyncWebRequestMethod;

class AsyncWebParameter {
 public:
  const String& value() const;
};

typedef std::function<String(const String&)> AwsTemplateProcessor;

class AsyncWebServerResponse {
 public:
  bool addHeader(const char* name, const char* value, bool replaceExisting = true);
};

class AsyncWebServerRequest {
 public:
  void send(AsyncWebServerResponse* response);
  void send(int code, const char* contentType = "", const char* content = "", AwsTemplateProcessor callback = nullptr);
  AsyncWebServerResponse* beginResponse_P(int code, const String& contentType, PGM_P content,
                                          AwsTemplateProcessor callback = nullptr);
  const AsyncWebParameter* getParam(const char* name, bool post = false, bool file = false) const;
};

typedef std::function<void(AsyncWebServerRequest* request)> ArRequestHandlerFunction;
typedef std::function<void(AsyncWebServerRequest* request, const String& filename, size_t index, uint8_t* data, size_t len, bool final)>
    ArUploadHandlerFunction;
typedef std::function<void(AsyncWebServerRequest* request, uint8_t* data, size_t len, size_t index, size_t total)> ArBodyHandlerFunction;

class AsyncURIMatcher {
 public:
  AsyncURIMatcher(const char* uri, uint16_t modifiers = 0);
};

class AsyncWebHandler {};
class AsyncCallbackWebHandler : public AsyncWebHandler {};
class AsyncStaticWebHandler : public AsyncWebHandler {
 public:
  AsyncStaticWebHandler& setDefaultFile(const char* filename);
  AsyncStaticWebHandler& setCacheControl(const char* cache_control);
};

// --- AsyncWebSocket.h
typedef struct {
  uint8_t message_opcode;
  uint32_t num;
  uint8_t final;
  uint8_t masked;
  uint8_t opcode;
  uint64_t len;
  uint8_t mask[4];
  uint64_t index;
} AwsFrameInfo;
typedef enum { WS_CONTINUATION, WS_TEXT, WS_BINARY, WS_DISCONNECT = 0x08, WS_PING, WS_PONG } AwsFrameType;
typedef enum { WS_EVT_CONNECT, WS_EVT_DISCONNECT, WS_EVT_PING, WS_EVT_PONG, WS_EVT_ERROR, WS_EVT_DATA } AwsEventType;

class AsyncWebSocket;
class AsyncWebSocketClient {
 public:
  uint32_t id() const;
  void setCloseClientOnQueueFull(bool close);
  bool canSend() const;
};
using AwsEventHandler = std::function<void(AsyncWebSocket* server, AsyncWebSocketClient* client, AwsEventType type,
                                           void* arg, uint8_t* data, size_t len)>;
#define DEFAULT_MAX_WS_CLIENTS 4
class AsyncWebSocket : public AsyncWebHandler {
 public:
  explicit AsyncWebSocket(const char* url, AwsEventHandler handler = nullptr);
  void close(uint32_t id, uint16_t code = 0, const char* message = NULL);
  void cleanupClients(uint16_t maxClients = DEFAULT_MAX_WS_CLIENTS);
  bool text(uint32_t id, const char* message, size_t len);
  void onEvent(AwsEventHandler handler);
};

class AsyncWebServer {
 public:
  AsyncWebServer(uint16_t port);
  void begin();
  AsyncWebHandler& addHandler(AsyncWebHandler* handler);
  AsyncCallbackWebHandler& on(AsyncURIMatcher uri, WebRequestMethodComposite method, ArRequestHandlerFunction onRequest,
                              ArUploadHandlerFunction onUpload = nullptr, ArBodyHandlerFunction onBody = nullptr);
  AsyncStaticWebHandler& serveStatic(const char* uri, fs::FS& fs, const char* path, const char* cache_control = NULL);
  void onNotFound(ArRequestHandlerFunction fn);
};
