// A register-level model of the PCA9685 for the host build: it accepts I2C write
// transactions as the chip does (register pointer, auto-increment, PRE_SCALE writable only
// in sleep, ALL_LED registers fanning out to every channel) and decodes what each output
// pin would do. It knows nothing of the protocol core, so it checks the core independently.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace hsagait {

class FakePca9685 {
 public:
  static constexpr int kOff = -1;
  static constexpr int kFullOn = -2;

  FakePca9685(uint8_t address, uint32_t oscillator_hz)
      : address_(address), oscillator_hz_(oscillator_hz) {
    for (auto& r : regs_) r = 0;
    regs_[0x00] = 0x11;  // MODE1 power-on: SLEEP | ALLCALL
    regs_[0x01] = 0x04;  // MODE2 power-on: OUTDRV
    for (int ch = 0; ch < 16; ++ch) regs_[0x06 + 4 * ch + 3] = 0x10;  // LEDn_OFF_H full off
    regs_[0xFD] = 0x10;
    regs_[0xFE] = 0x1E;  // PRE_SCALE power-on: 200 Hz
  }

  bool present = true;             // false: nothing ACKs (a missing or unpowered board)
  uint32_t awake_prescale_writes = 0;  // PRE_SCALE writes the chip ignored (SLEEP clear)
  uint32_t transactions = 0;

  // One write transaction; returns true if the chip ACKed it.
  bool write(uint8_t address, const uint8_t* data, size_t len) {
    if (!present || address != address_ || len == 0) return false;
    ++transactions;
    uint8_t ptr = data[0];
    for (size_t i = 1; i < len; ++i) {
      store(ptr, data[i]);
      if (regs_[0x00] & 0x20) ptr = static_cast<uint8_t>(ptr + 1);  // MODE1.AI
    }
    return true;
  }

  uint8_t reg(uint8_t r) const { return regs_[r]; }
  bool asleep() const { return (regs_[0x00] & 0x10) != 0; }
  uint8_t prescale() const { return regs_[0xFE]; }
  void set_oscillator_hz(uint32_t hz) { oscillator_hz_ = hz; }
  uint32_t oscillator_hz() const { return oscillator_hz_; }

  // What channel `ch` drives: kOff, kFullOn, or the high time in ticks (1..4095).
  int channel_ticks(int ch) const {
    const uint8_t* led = regs_ + 0x06 + 4 * ch;
    if (asleep() || (led[3] & 0x10)) return kOff;  // oscillator stopped, or full off
    if (led[1] & 0x10) return kFullOn;
    const int on = ((led[1] & 0x0F) << 8) | led[0];
    const int off = ((led[3] & 0x0F) << 8) | led[2];
    const int ticks = (off - on) & 0x0FFF;
    return ticks == 0 ? kOff : ticks;
  }

  // High time of channel `ch` in µs, or a negative code (kOff, kFullOn).
  double channel_us(int ch) const {
    const int t = channel_ticks(ch);
    if (t < 0) return t;
    return t * (prescale() + 1.0) * 1e6 / oscillator_hz_;
  }

 private:
  void store(uint8_t r, uint8_t v) {
    if (r == 0xFE) {
      if (asleep()) {
        regs_[r] = v < 3 ? 3 : v;  // the chip clamps PRE_SCALE to at least 3
      } else {
        ++awake_prescale_writes;
      }
      return;
    }
    if (r >= 0xFA && r <= 0xFD) {  // ALL_LED_*: written to every channel at once
      regs_[r] = v;
      for (int ch = 0; ch < 16; ++ch) regs_[0x06 + 4 * ch + (r - 0xFA)] = v;
      return;
    }
    if (r == 0x00) v &= 0x7F;  // RESTART reads back as 0 once handled
    if (r >= 0x46 && r <= 0xF9) return;  // reserved
    regs_[r] = v;
  }

  uint8_t address_;
  uint32_t oscillator_hz_;
  uint8_t regs_[256];
};

}  // namespace hsagait
