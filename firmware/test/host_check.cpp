// A PC build of the firmware's protocol and logic for tests/runtime/serial_link/
// test_golden_frames.py: reads one request per line on stdin, prints one answer per line.
//
//   enc hello SEQ VERSION | enc ack SEQ V BUILD SERIAL CPR PEAK CONT MOTOR
//   enc cmd SEQ TORQUE THUMB INDEX WD | enc state SEQ T ENC ACK TORQUE THUMB INDEX STATUS
//   enc release SEQ                           -> the frame, hex
//   parse HEX                                 -> "frame TYPE SEQ fields..." per frame, then
//                                                "end CRC_ERRORS MALFORMED"
//   fw HEX NOW_US                             -> the device logic handles the frames in HEX
//                                                (a HELLO prints its HELLO_ACK, hex)
//   fw-tick NOW_US | fw-fault BITS | fw-state SEQ NOW_US ENC -> (fw-state prints the STATE)
//
// Build: g++ -std=c++17 -O2 -I firmware/src firmware/test/host_check.cpp
#include <stdio.h>
#include <stdlib.h>

#include <string>
#include <iostream>
#include <sstream>

#include "device_logic.h"

using namespace teleoplab;

static std::string hex(const uint8_t* p, size_t n) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) { s += d[p[i] >> 4]; s += d[p[i] & 15]; }
  return s;
}

static std::string unhex(const std::string& h) {
  std::string out;
  for (size_t i = 0; i + 1 < h.size(); i += 2) out += static_cast<char>(strtol(h.substr(i, 2).c_str(), nullptr, 16));
  return out;
}

static void print_frame(const Frame& f) {
  Hello h; Command c; State s;
  printf("frame %u %u", f.type, f.seq);
  if (f.as(&h)) printf(" %u", h.version);
  else if (f.as(&c)) printf(" %d %d %d %u", c.torque_e4nm, c.thumb_mn, c.index_mn, c.watchdog_ms);
  else if (f.as(&s)) printf(" %u %d %u %d %d %d %u", s.t_us, s.encoder_counts, s.ack_seq, s.torque_e4nm, s.thumb_mn, s.index_mn, s.status);
  printf("\n");
}

int main() {
  DeviceLogic fw;
  Parser fw_parser;
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream in(line);
    std::string op;
    in >> op;
    uint8_t buf[kMaxFrame];
    size_t n = 0;
    if (op == "enc") {
      std::string kind; long seq; in >> kind >> seq;
      long a[8] = {0};
      for (long& v : a) in >> v;
      if (kind == "hello") n = encode(buf, seq, Hello{static_cast<uint16_t>(a[0])});
      else if (kind == "ack") n = encode(buf, seq, HelloAck{(uint16_t)a[0], (uint16_t)a[1], (uint32_t)a[2], (uint16_t)a[3], (uint16_t)a[4], (uint16_t)a[5], (uint16_t)a[6]});
      else if (kind == "cmd") n = encode(buf, seq, Command{(int16_t)a[0], (int16_t)a[1], (int16_t)a[2], (uint16_t)a[3]});
      else if (kind == "state") n = encode(buf, seq, State{(uint32_t)a[0], (int32_t)a[1], (uint16_t)a[2], (int16_t)a[3], (int16_t)a[4], (int16_t)a[5], (uint16_t)a[6]});
      else if (kind == "release") n = encode_release(buf, seq);
      printf("%s\n", hex(buf, n).c_str());
    } else if (op == "parse") {
      std::string h; in >> h;
      Parser p; Frame f;
      for (char ch : unhex(h)) if (p.feed(static_cast<uint8_t>(ch), &f)) print_frame(f);
      printf("end %u %u\n", p.crc_errors, p.malformed);
    } else if (op == "fw") {
      std::string h; unsigned long now; in >> h >> now;
      Frame f; Hello hello; Command cmd;
      uint32_t crc_before = fw_parser.crc_errors;
      std::string bytes = unhex(h);
      std::string acks;
      for (char ch : bytes) {
        if (!fw_parser.feed(static_cast<uint8_t>(ch), &f)) {
          for (; crc_before < fw_parser.crc_errors; ++crc_before) fw.on_crc_error();
          continue;
        }
        if (f.as(&hello)) { n = encode(buf, 0, fw.on_hello(hello)); acks += hex(buf, n); }
        else if (f.as(&cmd)) fw.on_command(f.seq, cmd, now);
        else if (f.is_release()) fw.on_release();
      }
      printf("%s\n", acks.c_str());
    } else if (op == "fw-tick") {
      unsigned long now; in >> now; fw.tick(now); printf("\n");
    } else if (op == "fw-fault") {
      unsigned bits; in >> bits; fw.inject_fault(bits); printf("\n");
    } else if (op == "fw-state") {
      long seq; unsigned long now; long enc; in >> seq >> now >> enc;
      n = encode(buf, seq, fw.state(now, enc));
      printf("%s\n", hex(buf, n).c_str());
    } else {
      printf("? %s\n", op.c_str());
    }
    fflush(stdout);
  }
  return 0;
}
