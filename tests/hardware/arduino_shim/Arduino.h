// Minimal stand-in for the Teensy Arduino core: just enough declarations for the test suite
// to type-check firmware/hsagait_servo/hsagait_servo.ino on the host (-fsyntax-only).
#pragma once
#include <stddef.h>
#include <stdint.h>

#define HIGH 1
#define LOW 0
#define OUTPUT 1

void pinMode(uint8_t pin, uint8_t mode);
void digitalWrite(uint8_t pin, uint8_t value);
uint32_t millis();
void delayMicroseconds(uint32_t us);

class usb_serial_class {
 public:
  void begin(long baud);
  int available();
  int read();
  int availableForWrite();
  size_t write(const uint8_t* data, size_t len);
  void send_now();
};
extern usb_serial_class Serial;
