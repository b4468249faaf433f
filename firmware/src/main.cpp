// Reference firmware of the wearable haptic gripper (dissertation §4.2.2) for a Teensy 4.x.
//
// The board runs the device's low-level loop and speaks docs/device-protocol.md on USB
// serial: protocol.h (frames, CRC, parser), device_logic.h (handshake, sequencing, watchdog,
// the limits of §4.2.2; checked against the Python emulator by
// tests/runtime/serial_link/test_golden_frames.py). This file is the hardware: the encoder,
// the three current drivers and their current sense, the 1 kHz control tick.
//
// Hardware assumed (see firmware/README.md): the Maxon RE13 + GP13A 275:1 + encoder 110778 of
// §4.2.2 on hardware quadrature decoder ENC1 (pins 0/1), and three H-bridge drivers with a
// current-sense output (e.g. TI DRV8876: PWM on IN1/IN2, IPROPI to an ADC pin) for the motor
// and the two BEI Kimco LA10-08-000A voice coils. The torque and force constants of your build
// are not in the dissertation: measure them and pass them as build flags (platformio.ini).
#include <Arduino.h>
#include <QuadEncoder.h>

#include "device_logic.h"

#ifndef MOTOR_NM_PER_A
#error "define MOTOR_NM_PER_A: output torque per motor amp (motor constant x 275 x gearbox efficiency), measured on your device"
#endif
#ifndef COIL_N_PER_A
#error "define COIL_N_PER_A: voice-coil force per amp (LA10-08-000A datasheet, checked on your device)"
#endif
#ifndef SENSE_A_PER_V
#error "define SENSE_A_PER_V: amps per volt at the ADC of your drivers' current-sense output"
#endif

using namespace teleoplab;

namespace {

struct Channel {  // one H-bridge: two PWM inputs and a current-sense ADC pin
  uint8_t in1, in2, sense, dir_sense;  // dir_sense: a digital pin giving the current's sign
  double units_per_a;                  // N·m or N per amp
  double integral = 0.0;

  void begin() const {
    pinMode(in1, OUTPUT); pinMode(in2, OUTPUT); pinMode(dir_sense, INPUT);
    analogWriteFrequency(in1, 20000); analogWriteFrequency(in2, 20000);
  }
  double measured_a() const {
    const double a = analogRead(sense) * (3.3 / 4095.0) * SENSE_A_PER_V;
    return digitalReadFast(dir_sense) ? -a : a;
  }
  // A PI current loop at the tick rate toward `target` (N·m or N): PWM duty, sign by bridge leg.
  void drive(double target) {
    const double error = target / units_per_a - measured_a();
    integral = constrain(integral + error * kTickS, -0.05, 0.05);
    const double duty = constrain(0.6 * error + 40.0 * integral, -1.0, 1.0);
    const int pwm = static_cast<int>(fabs(duty) * 4095.0);
    analogWrite(duty >= 0 ? in1 : in2, pwm);
    analogWrite(duty >= 0 ? in2 : in1, 0);
  }
  void off() { analogWrite(in1, 0); analogWrite(in2, 0); integral = 0.0; }
};

Channel motor{2, 3, A0, 9, MOTOR_NM_PER_A};
Channel thumb{4, 5, A1, 10, COIL_N_PER_A};
Channel index_coil{6, 7, A2, 11, COIL_N_PER_A};
QuadEncoder encoder(1, 0, 1);  // ENC1 on pins 0 (A) and 1 (B)

DeviceLogic logic;
Parser parser;
IntervalTimer control_timer;
volatile bool tick_due = false;
uint16_t tx_seq = 0;
int32_t last_counts = 0;
uint32_t over_limit_ticks = 0;
bool stated_this_tick = false;

constexpr int32_t kMaxCountsPerTick = 50;    // 4 mm/ms of aperture: far beyond a finger
constexpr double kOvercurrentFactor = 1.25;  // measured current beyond limit x this ...
constexpr uint32_t kOvercurrentTicks = 5;    // ... for this many ticks: FAULT_OVERCURRENT

void send_frame(const uint8_t* buf, size_t n) {
  if (Serial.availableForWrite() >= static_cast<int>(n)) Serial.write(buf, n);  // else drop
}

void send_state() {
  uint8_t buf[kMaxFrame];
  const size_t n = encode(buf, tx_seq++, logic.state(micros(), encoder.read()));
  send_frame(buf, n);
  stated_this_tick = true;
}

void on_frame(const Frame& f) {
  Hello hello; Command cmd;
  uint8_t buf[kMaxFrame];
  if (f.as(&hello)) {
    send_frame(buf, encode(buf, tx_seq++, logic.on_hello(hello)));
  } else if (f.as(&cmd)) {
    logic.on_command(f.seq, cmd, micros());
    send_state();  // every command is answered at once (the host's round trip)
  } else if (f.is_release()) {
    logic.on_release();
  }
}

void check_faults() {
  const int32_t counts = encoder.read();
  if (abs(counts - last_counts) > kMaxCountsPerTick) logic.inject_fault(kFaultEncoder);
  last_counts = counts;
  const bool over = fabs(motor.measured_a() * MOTOR_NM_PER_A) > kOvercurrentFactor * kMotorContinuousNm ||
                    fabs(thumb.measured_a() * COIL_N_PER_A) > kOvercurrentFactor * kCoilPeakN ||
                    fabs(index_coil.measured_a() * COIL_N_PER_A) > kOvercurrentFactor * kCoilPeakN;
  over_limit_ticks = over ? over_limit_ticks + 1 : 0;
  if (over_limit_ticks >= kOvercurrentTicks) logic.inject_fault(kFaultOvercurrent);
}

}  // namespace

void setup() {
  Serial.begin(2000000);  // USB CDC: the rate is ignored
  analogReadResolution(12);
  analogWriteResolution(12);
  motor.begin(); thumb.begin(); index_coil.begin();
  encoder.setInitConfig();
  encoder.init();
  control_timer.begin([] { tick_due = true; }, 1000);  // 1 kHz
}

void loop() {
  while (Serial.available() > 0) {
    Frame f;
    const uint32_t crc_before = parser.crc_errors;
    if (parser.feed(static_cast<uint8_t>(Serial.read()), &f)) on_frame(f);
    if (parser.crc_errors != crc_before) logic.on_crc_error();
  }
  if (!tick_due) return;
  tick_due = false;
  check_faults();
  logic.tick(micros());
  const Outputs& o = logic.out;
  if (logic.status & kFaultMask) {
    motor.off();                   // a faulted driver is not trusted with current
    thumb.drive(o.thumb_n);        // the coils still hold the platforms retracted
    index_coil.drive(o.index_n);
  } else {
    motor.drive(o.torque_nm); thumb.drive(o.thumb_n); index_coil.drive(o.index_n);
  }
  if (logic.session && !stated_this_tick) send_state();  // the 1 kHz heartbeat
  stated_this_tick = false;
}
