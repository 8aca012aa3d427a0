#include "servo_link.h"

#include "codec.h"

namespace hsagait {

namespace {

uint16_t get_u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }

uint32_t get_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

uint8_t* put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
  return p + 2;
}

uint8_t* put_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
  return p + 4;
}

}  // namespace

ServoLink::ServoLink(Board& board, const LinkOptions& options)
    : board_(board), options_(options), pca_(board, options.pca_address) {
  for (auto& lim : limits_) lim = {kDefaultMinUs, kDefaultNeutralUs, kDefaultMaxUs};
}

void ServoLink::begin(uint32_t now_ms) {
  started_ms_ = now_ms;
  last_valid_ms_ = now_ms;
  board_.output_enable(false);  // OE high until the first pulse command wrote its targets
  enabled_ = false;
  if (!pca_.begin(options_.oscillator_hz)) {
    ++counters_.i2c_errors;
    sticky_ |= kFlagI2cError;
  }
}

uint16_t ServoLink::flags() const {
  uint16_t f = sticky_;
  for (uint8_t ch = 0; ch < kChannels; ++ch) {
    if (out_us_[ch] != 0) f |= kFlagOutputsOn;
  }
  if (parked_) f |= kFlagParked;
  return f;
}

void ServoLink::feed(uint8_t byte, uint32_t now_ms) {
  if (byte == 0) {  // delimiter: whatever came before is one frame
    if (rx_overflow_) {
      ++counters_.frame_errors;
      sticky_ |= kFlagFrameError;
      error(kNak, kUnknownSequence, kErrFrame);
    } else if (rx_len_ > 0) {
      handle_frame(now_ms);
    }
    rx_len_ = 0;
    rx_overflow_ = false;
    return;
  }
  if (rx_len_ < sizeof rx_) {
    rx_[rx_len_++] = byte;
  } else {
    rx_overflow_ = true;  // drop the rest of this frame; resync at the next zero
  }
}

void ServoLink::handle_frame(uint32_t now_ms) {
  const long n = cobs_decode(rx_, rx_len_, frame_, sizeof frame_);
  if (n < static_cast<long>(kMinCommandFrame)) {
    ++counters_.frame_errors;
    sticky_ |= kFlagFrameError;
    error(kNak, n >= 2 ? frame_[1] : kUnknownSequence, kErrFrame);
    return;
  }
  const size_t len = static_cast<size_t>(n);
  const uint8_t seq = frame_[1];
  if (crc16(frame_, len - 2) != get_u16(frame_ + len - 2)) {
    ++counters_.crc_errors;
    sticky_ |= kFlagCrcError;
    error(kNak, seq, kErrCrc);
    return;
  }
  ++counters_.frames_ok;
  last_valid_ms_ = now_ms;  // any intact frame feeds the watchdog
  dispatch(frame_[0], seq, frame_ + 2, len - 4, now_ms);
}

void ServoLink::reply(uint8_t type, uint8_t seq, uint8_t status, const uint8_t* payload,
                      size_t len) {
  uint8_t raw[kMaxDecoded];
  if (len > sizeof raw - 5) len = sizeof raw - 5;
  raw[0] = type;
  raw[1] = seq;
  raw[2] = status;
  for (size_t i = 0; i < len; ++i) raw[3 + i] = payload[i];
  put_u16(raw + 3 + len, crc16(raw, 3 + len));
  uint8_t out[kMaxEncoded + 1];
  size_t m = cobs_encode(raw, 5 + len, out);
  out[m++] = 0;
  board_.send(out, m);
}

void ServoLink::error(uint8_t type, uint8_t seq, uint8_t status) {
  if (status == kErrCommand || status == kErrLength || status == kErrArgument) {
    ++counters_.command_errors;
    sticky_ |= kFlagCommandError;
  } else if (status == kErrI2c) {
    ++counters_.i2c_errors;
    sticky_ |= kFlagI2cError;
  }
  reply(type, seq, status, nullptr, 0);
}

uint16_t ServoLink::clamp(uint8_t ch, uint32_t pulse_us, bool* clamped) const {
  const ChannelLimits& lim = limits_[ch];
  if (pulse_us < lim.min_us) {
    *clamped = true;
    return lim.min_us;
  }
  if (pulse_us > lim.max_us) {
    *clamped = true;
    return lim.max_us;
  }
  return static_cast<uint16_t>(pulse_us);
}

// Nearest tick, kept inside the limits: the pulse the chip makes never leaves [min, max].
uint16_t ServoLink::ticks_for(uint8_t ch, uint16_t pulse_us) const {
  if (pulse_us == 0) return 0;
  uint32_t t = pca_.ticks_round(pulse_us);
  const uint32_t lo = pca_.ticks_ceil(limits_[ch].min_us);
  const uint32_t hi = pca_.ticks_floor(limits_[ch].max_us);
  if (t < lo) t = lo;
  if (t > hi) t = hi;
  if (t == 0) t = 1;
  if (t >= pca::kTicks) t = pca::kTicks - 1;
  return static_cast<uint16_t>(t);
}

void ServoLink::set_pulse(uint8_t ch, uint16_t pulse_us) {
  out_us_[ch] = pulse_us;
  out_ticks_[ch] = ticks_for(ch, pulse_us);
}

bool ServoLink::write_outputs() {
  const bool ok = pca_.write_all(out_ticks_);
  bool any = false;
  for (uint8_t ch = 0; ch < kChannels; ++ch) any = any || out_us_[ch] != 0;
  if (ok && any && !enabled_) {
    board_.output_enable(true);  // targets are in the chip: now let them out
    enabled_ = true;
  } else if (!any && enabled_) {
    board_.output_enable(false);
    enabled_ = false;
  }
  return ok;
}

void ServoLink::park(uint32_t now_ms) {
  (void)now_ms;
  ++counters_.watchdog_trips;
  sticky_ |= kFlagWatchdogTripped;
  parked_ = true;
  for (uint8_t ch = 0; ch < kChannels; ++ch) {
    if (options_.watchdog_action == kActionRelax) {
      set_pulse(ch, 0);
    } else if (out_us_[ch] != 0) {
      set_pulse(ch, limits_[ch].neutral_us);
    }
  }
  if (!write_outputs()) {
    ++counters_.i2c_errors;
    sticky_ |= kFlagI2cError;
  }
}

void ServoLink::poll(uint32_t now_ms) {
  if (parked_) return;
  bool any = false;
  for (uint8_t ch = 0; ch < kChannels; ++ch) any = any || out_us_[ch] != 0;
  if (any && static_cast<uint32_t>(now_ms - last_valid_ms_) >= options_.watchdog_ms) {
    park(now_ms);
  }
}

void ServoLink::dispatch(uint8_t cmd, uint8_t seq, const uint8_t* p, size_t len,
                         uint32_t now_ms) {
  const uint8_t type = static_cast<uint8_t>(cmd | kReplyBit);
  uint8_t out[kMaxDecoded - 5];
  uint8_t* o = out;
  bool clamped = false;
  uint16_t mask = 0;

  switch (cmd) {
    case kIdentify: {
      if (len != 0) return error(type, seq, kErrLength);
      *o++ = options_.protocol_version;
      *o++ = kFirmwareMajor;
      *o++ = kFirmwareMinor;
      *o++ = kFirmwarePatch;
      *o++ = kChannels;
      o = put_u16(o, kHardMinUs);
      o = put_u16(o, kHardMaxUs);
      for (const char* c = kFirmwareName; *c != 0 && o < out + sizeof out; ++c) {
        *o++ = static_cast<uint8_t>(*c);
      }
      break;
    }
    case kSetAll:
    case kSetOne:
    case kNeutral: {
      if (cmd == kSetAll && len != 2u * kChannels) return error(type, seq, kErrLength);
      if (cmd == kSetOne && len != 3) return error(type, seq, kErrLength);
      if (cmd == kNeutral && len != 0) return error(type, seq, kErrLength);
      if (cmd == kSetOne && p[0] >= kChannels) return error(type, seq, kErrArgument);
      for (uint8_t ch = 0; ch < kChannels; ++ch) {
        uint32_t want;
        if (cmd == kSetAll) {
          want = get_u16(p + 2 * ch);
        } else if (cmd == kSetOne) {
          if (ch != p[0]) continue;
          want = get_u16(p + 1);
        } else {
          want = limits_[ch].neutral_us;
        }
        bool c = false;
        const uint16_t pulse = want == 0 ? 0 : clamp(ch, want, &c);  // 0 turns a channel off
        if (c) mask |= static_cast<uint16_t>(1u << ch);
        set_pulse(ch, pulse);
      }
      commanded_ = true;
      parked_ = false;
      if (mask != 0) {
        ++counters_.clamp_events;
        sticky_ |= kFlagClamped;
      }
      last_clamped_ = mask;
      if (!write_outputs()) return error(type, seq, kErrI2c);
      o = put_u16(o, mask);
      break;
    }
    case kRelax: {
      if (len != 0) return error(type, seq, kErrLength);
      for (uint8_t ch = 0; ch < kChannels; ++ch) set_pulse(ch, 0);
      parked_ = false;
      if (!write_outputs()) return error(type, seq, kErrI2c);
      break;
    }
    case kStatus: {
      if (len != 1) return error(type, seq, kErrLength);
      if (p[0] > 1) return error(type, seq, kErrArgument);
      uint16_t outputs = 0;
      for (uint8_t ch = 0; ch < kChannels; ++ch) {
        if (out_us_[ch] != 0) outputs |= static_cast<uint16_t>(1u << ch);
      }
      o = put_u16(o, flags());
      o = put_u16(o, outputs);
      o = put_u16(o, last_clamped_);
      o = put_u32(o, counters_.frames_ok);
      o = put_u32(o, counters_.crc_errors);
      o = put_u32(o, counters_.frame_errors);
      o = put_u32(o, counters_.command_errors);
      o = put_u32(o, counters_.watchdog_trips);
      o = put_u32(o, counters_.clamp_events);
      o = put_u32(o, counters_.i2c_errors);
      o = put_u32(o, now_ms - started_ms_);
      o = put_u16(o, options_.watchdog_ms);
      *o++ = options_.watchdog_action;
      *o++ = pca_.prescale();
      o = put_u32(o, pca_.oscillator_hz());
      if (p[0] == 1) sticky_ = 0;
      break;
    }
    case kWatchdog: {
      if (len != 3) return error(type, seq, kErrLength);
      const uint16_t ms = get_u16(p);
      if (ms < kWatchdogMinMs || ms > kWatchdogMaxMs || p[2] > kActionRelax) {
        return error(type, seq, kErrArgument);
      }
      options_.watchdog_ms = ms;
      options_.watchdog_action = p[2];
      break;
    }
    case kLimits: {
      if (len != 7) return error(type, seq, kErrLength);
      const uint8_t ch = p[0];
      const ChannelLimits lim = {get_u16(p + 1), get_u16(p + 3), get_u16(p + 5)};
      if (ch >= kChannels || lim.min_us < kHardMinUs || lim.max_us > kHardMaxUs ||
          !(lim.min_us <= lim.neutral_us && lim.neutral_us <= lim.max_us)) {
        return error(type, seq, kErrArgument);
      }
      limits_[ch] = lim;
      if (out_us_[ch] != 0) {  // a running channel obeys its new limits at once
        set_pulse(ch, clamp(ch, out_us_[ch], &clamped));
        if (clamped) {
          mask = static_cast<uint16_t>(1u << ch);
          ++counters_.clamp_events;
          sticky_ |= kFlagClamped;
        }
        if (!write_outputs()) return error(type, seq, kErrI2c);
      }
      o = put_u16(o, mask);
      break;
    }
    case kPwm: {
      if (len != 4) return error(type, seq, kErrLength);
      const uint32_t hz = get_u32(p);
      if (hz < kOscillatorMinHz || hz > kOscillatorMaxHz) return error(type, seq, kErrArgument);
      if (hz != pca_.oscillator_hz()) {
        // New tick length: asleep, rewrite every channel's ticks from its pulse, then wake.
        bool ok = pca_.sleep_with_oscillator(hz);
        for (uint8_t ch = 0; ch < kChannels; ++ch) out_ticks_[ch] = ticks_for(ch, out_us_[ch]);
        ok = write_outputs() && ok;
        ok = pca_.wake() && ok;
        if (!ok) return error(type, seq, kErrI2c);
      }
      *o++ = pca_.prescale();
      break;
    }
    default:
      return error(type, seq, kErrCommand);
  }
  reply(type, seq, kOk, out, static_cast<size_t>(o - out));
}

}  // namespace hsagait
