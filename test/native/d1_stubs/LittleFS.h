// Compile-check stub: FS/File (esp8266/Arduino f946290, cores/esp8266/FS.h) and LittleFS.
#pragma once
#include "Arduino.h"

namespace fs {
class File {
 public:
  size_t write(const uint8_t* buf, size_t size);
  int read(uint8_t* buf, size_t size);
  size_t size() const;
  void close();
  operator bool() const;
};
class FS {
 public:
  bool begin();
  File open(const char* path, const char* mode);
  bool exists(const char* path);
  bool remove(const char* path);
  bool rename(const char* pathFrom, const char* pathTo);
};
}  // namespace fs
using fs::File;
using fs::FS;
extern FS LittleFS;
