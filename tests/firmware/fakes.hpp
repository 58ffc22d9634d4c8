// Small fake hardware for the firmware tests: a clock the test moves, sensors that follow a
// scripted attitude, an in-memory UART with a bounded transmit buffer, and NV memory whose next
// write can be cut short after N bytes (a power loss).
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <functional>
#include <vector>

#include "ahrs/hal/hal.hpp"

namespace fw_test {

class FakeClock : public ahrs::app::Clock {
 public:
  uint64_t now_us() override { return t_us; }
  uint64_t t_us = 0;
};

// Readings come from a function of device time, so a test can script a calibration manoeuvre.
class ScriptedSensors : public ahrs::app::Sensors {
 public:
  using Script = std::function<ahrs::app::SensorReading(uint64_t t_us)>;
  explicit ScriptedSensors(Script s) : script_(std::move(s)) {}
  ahrs::app::SensorInfo info() const override {
    ahrs::app::SensorInfo i{};
    std::strncpy(i.model, "fake-scripted", sizeof i.model - 1);
    i.mag_scale = 0.1f;
    i.acc_scale = acc_scale;
    i.gyro_scale = 1.0f / 16.0f;
    i.mag_full_scale = 3276.7f;
    i.acc_full_scale = 8.0f;
    i.gyro_full_scale = 2000.0f;
    return i;
  }
  bool read(uint64_t now_us, ahrs::app::SensorReading& out) override {
    if (fail) return false;
    ++reads;
    last_read_us = now_us;
    out = script_(now_us);
    return true;
  }
  void set(Script s) { script_ = std::move(s); }
  float acc_scale = 1.0f / 4096.0f;  // 0: a board without an accelerometer (takes effect at boot)
  uint64_t reads = 0;
  uint64_t last_read_us = 0;
  bool fail = false;  // every read fails (a sensor that stopped answering)

 private:
  Script script_;
};

// Host side bytes: `rx` are bytes the board will read, `tx` what it wrote. tx_room limits how much
// the board may write before the host drains it (a full UART FIFO).
class MemUart : public ahrs::app::Uart {
 public:
  size_t read(uint8_t* buf, size_t max) override {
    size_t n = 0;
    while (n < max && !rx.empty()) {
      buf[n++] = rx.front();
      rx.pop_front();
    }
    return n;
  }
  size_t write(const uint8_t* buf, size_t n) override {
    size_t room = tx_room == SIZE_MAX ? n : (tx_room > tx.size() ? tx_room - tx.size() : 0);
    const size_t k = n < room ? n : room;
    tx.insert(tx.end(), buf, buf + k);
    return k;
  }
  std::deque<uint8_t> rx;
  std::vector<uint8_t> tx;
  size_t tx_room = SIZE_MAX;
};

class MemNv : public ahrs::app::NvStorage {
 public:
  explicit MemNv(uint32_t size, uint8_t fill = 0xFF) : mem(size, fill) {}
  uint32_t size() const override { return static_cast<uint32_t>(mem.size()); }
  bool read(uint32_t offset, uint8_t* buf, uint32_t n) override {
    if (offset + n > mem.size()) return false;
    std::memcpy(buf, mem.data() + offset, n);
    return true;
  }
  bool write(uint32_t offset, const uint8_t* buf, uint32_t n) override {
    if (offset + n > mem.size()) return false;
    ++writes;
    if (dead) return false;
    if (cut_after >= 0) {
      // Power loss: only the first cut_after bytes reach the memory, then nothing more.
      const uint32_t k = static_cast<uint32_t>(cut_after) < n ? static_cast<uint32_t>(cut_after) : n;
      std::memcpy(mem.data() + offset, buf, k);
      cut_after -= static_cast<int64_t>(k);
      if (k < n) {
        dead = true;
        return false;
      }
      return true;
    }
    std::memcpy(mem.data() + offset, buf, n);
    return true;
  }
  std::vector<uint8_t> mem;
  int64_t cut_after = -1;  // bytes still written before the power goes; -1: no cut
  bool dead = false;
  uint32_t writes = 0;
};

}  // namespace fw_test
