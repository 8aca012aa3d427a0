// What the protocol core needs from the board it runs on. The Teensy sketch implements it
// with Wire and USB serial; the host build implements it with a fake PCA9685 and a pty.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace hsagait {

class Board {
 public:
  virtual ~Board() = default;
  // One I2C write transaction (START, address, data..., STOP). True if every byte was ACKed.
  virtual bool i2c_write(uint8_t address, const uint8_t* data, size_t len) = 0;
  virtual void delay_us(uint32_t us) = 0;
  // Drive the PCA9685 OE pin (active low on the chip); a no-op where it is not wired.
  virtual void output_enable(bool enabled) = 0;
  // Send bytes to the host; may drop them if the link cannot take them now.
  virtual void send(const uint8_t* data, size_t len) = 0;
};

}  // namespace hsagait
