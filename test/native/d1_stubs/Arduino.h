// Compile-check stub: the Arduino/ESP8266 core declarations our glue uses, transcribed from
// esp8266/Arduino f946290 (cores/esp8266/{Arduino.h,Esp.h,HardwareSerial.h,WString.h}).
// Declarations only: this checks our code against our transcription, not the real core.
#pragma once
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <functional>

#define PROGMEM
typedef const char* PGM_P;
#define HIGH 0x1
#define LOW 0x0
#define OUTPUT 0x01

unsigned long millis();
void pinMode(uint8_t pin, uint8_t mode);
void digitalWrite(uint8_t pin, uint8_t val);

class String {
 public:
  String(const char* cstr = "");
  const char* c_str() const;
};

class HardwareSerial {
 public:
  void begin(unsigned long baud);
  size_t setRxBufferSize(size_t size);
  int available(void);
  int read(uint8_t* buffer, size_t size);
  int availableForWrite(void);
  size_t write(const uint8_t* buffer, size_t size);
};
extern HardwareSerial Serial;

class EspClass {
 public:
  static void restart();
  static uint32_t getChipId();
  static uint32_t getFreeHeap();
};
extern EspClass ESP;
