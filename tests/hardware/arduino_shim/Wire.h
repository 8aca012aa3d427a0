// Minimal stand-in for Teensy 4 Wire (WireIMXRT.h); see Arduino.h beside this file.
#pragma once
#include "Arduino.h"

#define BUFFER_LENGTH 136

class TwoWire {
 public:
  void begin();
  void setClock(uint32_t hz);
  void beginTransmission(uint8_t address);
  size_t write(const uint8_t* data, size_t len);
  uint8_t endTransmission();
};
extern TwoWire Wire;
