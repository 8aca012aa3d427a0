// hsagait servo firmware for the Teensy 4.0 + Adafruit PCA9685 16-channel PWM board.
//
// USB serial in, I2C out: the portable protocol core (src/core, no Arduino headers) parses
// framed, checked commands from hsagait and drives the PCA9685 at 50 Hz. All the logic lives
// in the core, which the host build compiles and tests; this file only binds it to the board.
// Protocol: docs/protocol.md. Build and flash: firmware/README.md.
#include <Arduino.h>
#include <Wire.h>

#include "src/core/protocol.h"
#include "src/core/servo_link.h"

// ---- wiring and board settings -------------------------------------------------------------
// PCA9685 on Wire (Teensy 4.0: SDA pin 18, SCL pin 19), address 0x40 (no jumpers bridged).
static const uint8_t kPcaAddress = hsagait::kDefaultPcaAddress;
static const uint32_t kI2cClockHz = 400000;  // fast mode: 65-byte update in about 1.5 ms
// Optional: PCA9685 OE (active low) wired to this Teensy pin keeps outputs disabled until the
// first command has written its targets. -1 = not wired (the Adafruit board pulls OE low).
static const int kOutputEnablePin = -1;
// Measured PCA9685 oscillator; hsagait sends serial.pca9685_oscillator_hz at every connection,
// so this only matters before the first connection.
static const uint32_t kOscillatorHz = hsagait::kDefaultOscillatorHz;
// ----------------------------------------------------------------------------------------------

// One update is the register byte plus 64 LED bytes in a single transaction.
#if defined(BUFFER_LENGTH)
static_assert(BUFFER_LENGTH >= 65,
              "Wire buffer too small for a 16-channel auto-increment write: use Teensyduino "
              "1.54 or newer (Teensy 4 Wire buffer 136 bytes)");
#endif

class TeensyBoard : public hsagait::Board {
 public:
  bool i2c_write(uint8_t address, const uint8_t* data, size_t len) override {
    Wire.beginTransmission(address);
    Wire.write(data, len);
    return Wire.endTransmission() == 0;
  }
  void delay_us(uint32_t us) override { delayMicroseconds(us); }
  void output_enable(bool enabled) override {
    if (kOutputEnablePin >= 0) digitalWrite(kOutputEnablePin, enabled ? LOW : HIGH);
  }
  void send(const uint8_t* data, size_t len) override {
    // Never block on a host that stopped reading: the watchdog must keep running.
    if (Serial.availableForWrite() >= static_cast<int>(len)) {
      Serial.write(data, len);
      Serial.send_now();
    }
  }
};

static TeensyBoard board;
static hsagait::LinkOptions options() {
  hsagait::LinkOptions o;
  o.pca_address = kPcaAddress;
  o.oscillator_hz = kOscillatorHz;
  return o;
}
static hsagait::ServoLink link(board, options());

void setup() {
  if (kOutputEnablePin >= 0) {
    pinMode(kOutputEnablePin, OUTPUT);
    digitalWrite(kOutputEnablePin, HIGH);  // outputs disabled from the first instant
  }
  Wire.begin();
  Wire.setClock(kI2cClockHz);
  Serial.begin(115200);  // USB serial: the baud rate is ignored, the link runs at USB speed
  link.begin(millis());
}

void loop() {
  int n = Serial.available();
  while (n-- > 0) {
    const int c = Serial.read();
    if (c < 0) break;
    link.feed(static_cast<uint8_t>(c), millis());
  }
  link.poll(millis());
}
