// The wire protocol of the wearable haptic gripper (docs/device-protocol.md), device side.
//
// Portable C++17, no Arduino headers: the same file builds for the Teensy 4 and on a PC
// (firmware/test/host_check.cpp), where tests/runtime/serial_link/test_golden_frames.py
// checks it byte for byte against the Python side
// (src/teleoplab/runtime/serial_link/protocol.py) and the golden frames of
// firmware/test/golden_frames.json.
//
// Frame: A5 5A | type u8 | seq u16 | length u8 | payload | crc u16, little-endian. CRC-16/
// CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final XOR) over type..payload.
#pragma once

#include <stddef.h>
#include <stdint.h>
#include <string.h>

namespace teleoplab {

constexpr uint16_t kProtocolVersion = 1;
constexpr uint8_t kSync0 = 0xA5, kSync1 = 0x5A;
constexpr size_t kHeaderSize = 6, kCrcSize = 2, kMaxPayload = 64;
constexpr size_t kMaxFrame = kHeaderSize + kMaxPayload + kCrcSize;

enum FrameType : uint8_t {
  kHello = 0x01, kCommand = 0x02, kRelease = 0x03, kHelloAck = 0x81, kState = 0x82,
};

enum Status : uint16_t {
  kArmed = 1u << 0, kWatchdog = 1u << 1, kMotorClipped = 1u << 2, kThumbClipped = 1u << 3,
  kIndexClipped = 1u << 4, kRxCrcError = 1u << 5, kRxOutOfOrder = 1u << 6,
  kFaultOvercurrent = 1u << 8, kFaultEncoder = 1u << 9, kFaultVersion = 1u << 10,
};
constexpr uint16_t kFaultMask = kFaultOvercurrent | kFaultEncoder | kFaultVersion;

struct Hello { uint16_t version; };
struct HelloAck {
  uint16_t version, firmware_build;
  uint32_t serial_number;
  uint16_t counts_per_rev, coil_peak_mn, coil_continuous_mn, motor_continuous_e4nm;
};
struct Command { int16_t torque_e4nm, thumb_mn, index_mn; uint16_t watchdog_ms; };
struct State {
  uint32_t t_us; int32_t encoder_counts; uint16_t ack_seq;
  int16_t torque_e4nm, thumb_mn, index_mn; uint16_t status;
};

// CRC-16/CCITT-FALSE, bitwise (the check value of "123456789" is 0x29B1).
inline uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc = 0xFFFF) {
  for (size_t i = 0; i < n; ++i) {
    crc ^= static_cast<uint16_t>(data[i]) << 8;
    for (int b = 0; b < 8; ++b) crc = (crc & 0x8000) ? (crc << 1) ^ 0x1021 : (crc << 1);
  }
  return crc;
}

// Little-endian field writer/reader (the Teensy's Cortex-M7 is little-endian too, but the
// wire is defined byte by byte, so the code does not depend on it).
struct Writer {
  uint8_t* p;
  void u8(uint8_t v) { *p++ = v; }
  void u16(uint16_t v) { u8(v & 0xFF); u8(v >> 8); }
  void u32(uint32_t v) { u16(v & 0xFFFF); u16(v >> 16); }
  void i16(int16_t v) { u16(static_cast<uint16_t>(v)); }
  void i32(int32_t v) { u32(static_cast<uint32_t>(v)); }
};
struct Reader {
  const uint8_t* p;
  uint8_t u8() { return *p++; }
  uint16_t u16() { uint16_t lo = u8(); return lo | static_cast<uint16_t>(u8()) << 8; }
  uint32_t u32() { uint32_t lo = u16(); return lo | static_cast<uint32_t>(u16()) << 16; }
  int16_t i16() { return static_cast<int16_t>(u16()); }
  int32_t i32() { return static_cast<int32_t>(u32()); }
};

// Frame `payload_len` bytes already written at out + kHeaderSize; returns the frame length.
inline size_t finish_frame(uint8_t* out, uint8_t type, uint16_t seq, uint8_t payload_len) {
  Writer w{out};
  w.u8(kSync0); w.u8(kSync1); w.u8(type); w.u16(seq); w.u8(payload_len);
  const size_t body = kHeaderSize + payload_len;
  const uint16_t crc = crc16(out + 2, body - 2);
  Writer c{out + body};
  c.u16(crc);
  return body + kCrcSize;
}

inline size_t encode(uint8_t* out, uint16_t seq, const Hello& m) {
  Writer w{out + kHeaderSize}; w.u16(m.version);
  return finish_frame(out, kHello, seq, 2);
}
inline size_t encode(uint8_t* out, uint16_t seq, const HelloAck& m) {
  Writer w{out + kHeaderSize};
  w.u16(m.version); w.u16(m.firmware_build); w.u32(m.serial_number); w.u16(m.counts_per_rev);
  w.u16(m.coil_peak_mn); w.u16(m.coil_continuous_mn); w.u16(m.motor_continuous_e4nm);
  return finish_frame(out, kHelloAck, seq, 16);
}
inline size_t encode(uint8_t* out, uint16_t seq, const Command& m) {
  Writer w{out + kHeaderSize};
  w.i16(m.torque_e4nm); w.i16(m.thumb_mn); w.i16(m.index_mn); w.u16(m.watchdog_ms);
  return finish_frame(out, kCommand, seq, 8);
}
inline size_t encode(uint8_t* out, uint16_t seq, const State& m) {
  Writer w{out + kHeaderSize};
  w.u32(m.t_us); w.i32(m.encoder_counts); w.u16(m.ack_seq); w.i16(m.torque_e4nm);
  w.i16(m.thumb_mn); w.i16(m.index_mn); w.u16(m.status);
  return finish_frame(out, kState, seq, 18);
}
inline size_t encode_release(uint8_t* out, uint16_t seq) { return finish_frame(out, kRelease, seq, 0); }

// One frame the parser found (its payload decoded by the accessors below).
struct Frame {
  uint8_t type;
  uint16_t seq;
  uint8_t length;
  uint8_t payload[kMaxPayload];
  bool as(Hello* m) const {
    if (type != kHello || length != 2) return false;
    Reader r{payload}; m->version = r.u16(); return true;
  }
  bool as(Command* m) const {
    if (type != kCommand || length != 8) return false;
    Reader r{payload};
    m->torque_e4nm = r.i16(); m->thumb_mn = r.i16(); m->index_mn = r.i16();
    m->watchdog_ms = r.u16();
    return true;
  }
  bool as(State* m) const {
    if (type != kState || length != 18) return false;
    Reader r{payload};
    m->t_us = r.u32(); m->encoder_counts = r.i32(); m->ack_seq = r.u16();
    m->torque_e4nm = r.i16(); m->thumb_mn = r.i16(); m->index_mn = r.i16(); m->status = r.u16();
    return true;
  }
  bool is_release() const { return type == kRelease && length == 0; }
};

// Streaming parser: feed bytes one at a time; a whole frame with a good CRC is returned.
// Garbage before a sync is skipped; a bad CRC or an impossible length drops the two sync
// bytes and rescans what followed them (so a frame inside a corrupted one is still found),
// as the Python FrameParser does.
class Parser {
 public:
  uint32_t crc_errors = 0, malformed = 0, garbage_bytes = 0;

  // true when `frame` holds a new frame
  bool feed(uint8_t byte, Frame* frame) {
    if (n_ == sizeof(buf_)) drop(1);  // cannot happen with kMaxPayload checks; kept safe
    buf_[n_++] = byte;
    return scan(frame);
  }

 private:
  uint8_t buf_[kMaxFrame];
  size_t n_ = 0;

  void drop(size_t k) { memmove(buf_, buf_ + k, n_ - k); n_ -= k; }

  bool scan(Frame* frame) {
    for (;;) {
      size_t start = 0;  // find the sync
      while (start < n_ && !(buf_[start] == kSync0 && (start + 1 == n_ || buf_[start + 1] == kSync1))) ++start;
      if (start) { garbage_bytes += start; drop(start); }
      if (n_ < kHeaderSize) return false;
      const uint8_t length = buf_[5];
      if (length > kMaxPayload) { ++malformed; drop(2); continue; }
      const size_t end = kHeaderSize + length + kCrcSize;
      if (n_ < end) return false;
      const uint16_t crc = buf_[end - 2] | static_cast<uint16_t>(buf_[end - 1]) << 8;
      if (crc16(buf_ + 2, end - 4) != crc) { ++crc_errors; drop(2); continue; }
      frame->type = buf_[2];
      frame->seq = buf_[3] | static_cast<uint16_t>(buf_[4]) << 8;
      frame->length = length;
      memcpy(frame->payload, buf_ + kHeaderSize, length);
      drop(end);
      return true;
    }
  }
};

// Serial-number arithmetic on 16 bits (RFC 1982).
inline bool seq_newer(uint16_t seq, uint16_t than) {
  const uint16_t d = static_cast<uint16_t>(seq - than);
  return d != 0 && d < 0x8000;
}

}  // namespace teleoplab
