// The device's logic: handshake, command sequencing, the watchdog and the limits of §4.2.2.
//
// No I/O, no clock of its own: main.cpp (the Teensy) and firmware/test/host_check.cpp (the
// PC) feed it frames and the device time in µs. It is the C++ twin of
// src/teleoplab/runtime/serial_link/firmware.py, which the emulator runs;
// tests/runtime/serial_link/test_golden_frames.py drives both with one script and compares
// every STATE frame byte for byte.
//
// Limits, whatever the host sends: motor torque within ±0.363 N·m (continuous, §4.2.2); each
// voice coil within ±6.7 N (short-term) and, through an I²t budget, 2.7 N continuously
// (§4.2.2; the 2 s a cool coil may stay at 6.7 N is teleoplab.haptics.thermal's parameter,
// not a datasheet figure). Host silence: once no command has arrived for the deadline the
// last command asked for (default 20 ms, at most 100 ms), the next 1 kHz tick sets the torque
// to zero and retracts both platforms (-1 N each).
#pragma once

#include <math.h>

#include "protocol.h"

namespace teleoplab {

constexpr double kMotorContinuousNm = 0.363;  // §4.2.2
constexpr double kCoilPeakN = 6.7;            // §4.2.2, short-term
constexpr double kCoilContinuousN = 2.7;      // §4.2.2, continuous
constexpr double kCoilPeakDurationS = 2.0;    // teleoplab.haptics.thermal's default
constexpr double kRetractForceN = 1.0;
constexpr double kTickS = 1e-3;               // the control tick: 1 kHz
constexpr uint16_t kWatchdogDefaultMs = 20, kWatchdogMaxMs = 100;
constexpr uint16_t kCountsPerRev = 4400;      // §4.2.2, per gearbox output revolution
constexpr uint16_t kFirmwareBuild = 1;

struct Outputs {  // torque [N·m], coil forces [N] (> 0 presses the platform on the pad)
  double torque_nm = 0.0, thumb_n = -kRetractForceN, index_n = -kRetractForceN;
};

// One sample of the I²t limit (teleoplab.haptics.thermal.limit_sample, line for line).
inline double limit_sample(double demand, double peak, double cont2, double budget, double heat,
                           double dt, double* heat_after) {
  const double headroom = cont2 + (budget - heat) / dt;
  double allowed = peak;
  if (headroom < allowed * allowed) allowed = sqrt(cont2 > headroom ? cont2 : headroom);
  double force = -allowed > demand ? -allowed : demand;
  force = allowed < force ? allowed : force;
  double h = heat + (force * force - cont2) * dt;
  h = h < 0.0 ? 0.0 : h;
  *heat_after = budget < h ? budget : h;
  return force;
}

inline int16_t wire_torque(double nm) { return static_cast<int16_t>(nearbyint(nm * 10000.0)); }
inline int16_t wire_force(double n) { return static_cast<int16_t>(nearbyint(n * 1000.0)); }

class DeviceLogic {
 public:
  uint16_t status = 0;
  bool session = false;
  Outputs out;
  uint16_t ack_seq = 0;
  uint32_t commands = 0, rx_gaps = 0;

  explicit DeviceLogic(uint16_t version = kProtocolVersion, uint32_t serial_number = 1)
      : version_(version), serial_number_(serial_number) {}

  // A HELLO: returns the HELLO_ACK to send.
  HelloAck on_hello(const Hello& m) {
    session = true;
    disarm();
    status &= ~(kFaultMask | kWatchdog);
    have_seq_ = false;
    heat_[0] = heat_[1] = 0.0;
    if (m.version == version_) status |= kArmed; else status |= kFaultVersion;
    return HelloAck{version_, kFirmwareBuild, serial_number_, kCountsPerRev,
                    static_cast<uint16_t>(wire_force(kCoilPeakN)),
                    static_cast<uint16_t>(wire_force(kCoilContinuousN)),
                    static_cast<uint16_t>(wire_torque(kMotorContinuousNm))};
  }

  void on_release() { session = false; disarm(); }
  void on_crc_error() { status |= kRxCrcError; }
  void inject_fault(uint16_t fault) { status |= fault & kFaultMask; disarm(); }

  void on_command(uint16_t seq, const Command& c, uint32_t now_us) {
    if (!(status & kArmed)) return;
    if (have_seq_ && !seq_newer(seq, last_seq_)) { status |= kRxOutOfOrder; return; }
    if (have_seq_) rx_gaps += static_cast<uint16_t>(seq - last_seq_) - 1u;
    have_seq_ = true;
    last_seq_ = ack_seq = seq;
    ++commands;
    last_command_us_ = now_us;
    const uint16_t wd = c.watchdog_ms ? c.watchdog_ms : kWatchdogDefaultMs;
    deadline_us_ = static_cast<uint32_t>(wd < kWatchdogMaxMs ? wd : kWatchdogMaxMs) * 1000u;
    status &= ~kWatchdog;
    demand_.torque_nm = c.torque_e4nm / 10000.0;
    demand_.thumb_n = c.thumb_mn / 1000.0;
    demand_.index_n = c.index_mn / 1000.0;
    apply(false);
  }

  // The 1 kHz control tick: the watchdog, then the limits (the coils' heat advances a tick).
  void tick(uint32_t now_us) {
    const bool armed = status & kArmed;
    if (armed && now_us - last_command_us_ > deadline_us_) status |= kWatchdog;
    if (!armed || (status & kWatchdog)) demand_ = Outputs();
    apply(true);
  }

  // The STATE of now; clears the since-last-state flags.
  State state(uint32_t now_us, int32_t encoder_counts) {
    State s{now_us, encoder_counts, ack_seq, wire_torque(out.torque_nm), wire_force(out.thumb_n),
            wire_force(out.index_n), status};
    status &= ~(kRxCrcError | kRxOutOfOrder);
    return s;
  }

 private:
  uint16_t version_;
  uint32_t serial_number_;
  Outputs demand_;
  double heat_[2] = {0.0, 0.0};
  const double budget_ =
      (kCoilPeakN * kCoilPeakN - kCoilContinuousN * kCoilContinuousN) * kCoilPeakDurationS;
  bool have_seq_ = false;
  uint16_t last_seq_ = 0;
  uint32_t last_command_us_ = 0, deadline_us_ = kWatchdogDefaultMs * 1000u;

  void disarm() { status &= ~kArmed; demand_ = Outputs(); out = Outputs(); }

  void apply(bool advance) {
    const Outputs d = demand_;
    double torque = d.torque_nm < -kMotorContinuousNm ? -kMotorContinuousNm : d.torque_nm;
    torque = torque > kMotorContinuousNm ? kMotorContinuousNm : torque;
    uint16_t flags = torque != d.torque_nm ? kMotorClipped : 0;
    const double cont2 = kCoilContinuousN * kCoilContinuousN;
    const double demands[2] = {d.thumb_n, d.index_n};
    const uint16_t bits[2] = {kThumbClipped, kIndexClipped};
    double forces[2];
    for (int i = 0; i < 2; ++i) {
      double heat;
      forces[i] = limit_sample(demands[i], kCoilPeakN, cont2, budget_, heat_[i], kTickS, &heat);
      if (advance) heat_[i] = heat;
      if (forces[i] != demands[i]) flags |= bits[i];
    }
    status = (status & ~(kMotorClipped | kThumbClipped | kIndexClipped)) | flags;
    out.torque_nm = torque; out.thumb_n = forces[0]; out.index_n = forces[1];
  }
};

}  // namespace teleoplab
