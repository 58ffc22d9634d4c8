// The board's hardware, as the portable firmware application sees it: four small interfaces
// passed by reference (no globals), implemented by the host emulator (firmware/ports/emu) and by
// the Cortex-M4F port (firmware/ports/mps2). Destructors are protected and non-virtual: nothing
// is ever deleted through these interfaces, and a virtual destructor would pull operator delete
// (and so the heap) into the bare-metal image.
#pragma once
#include <cstddef>
#include <cstdint>

namespace ahrs::app {

// One reading of all sensors in counts, body axes x forward, y right, z down (NED).
struct SensorReading {
  int16_t mag[3];
  int16_t acc[3];
  int16_t gyro[3];
  int16_t temperature_centi;  // °C × 100
};

struct SensorInfo {
  char model[24];          // NUL-terminated, e.g. "emu-rouv"
  float mag_scale;         // µT per count
  float acc_scale;         // g per count
  float gyro_scale;        // °/s per count
  float mag_full_scale;    // ± µT
  float acc_full_scale;    // ± g
  float gyro_full_scale;   // ± °/s
};

class Sensors {
 public:
  virtual SensorInfo info() const = 0;
  // Samples all sensors at device time now_us. False when no reading is available.
  virtual bool read(uint64_t now_us, SensorReading& out) = 0;

 protected:
  ~Sensors() = default;
};

// Device time: a monotonic 64-bit microsecond counter from boot.
class Clock {
 public:
  virtual uint64_t now_us() = 0;

 protected:
  ~Clock() = default;
};

// The serial link to the host. Both calls are non-blocking and return the bytes moved.
class Uart {
 public:
  virtual size_t read(uint8_t* buf, size_t max) = 0;
  virtual size_t write(const uint8_t* buf, size_t n) = 0;

 protected:
  ~Uart() = default;
};

// Non-volatile memory, byte addressed. A write may be cut short by a power loss, which is why the
// calibration store keeps two slots with sequence numbers and CRCs.
class NvStorage {
 public:
  virtual uint32_t size() const = 0;
  [[nodiscard]] virtual bool read(uint32_t offset, uint8_t* buf, uint32_t n) = 0;
  [[nodiscard]] virtual bool write(uint32_t offset, const uint8_t* buf, uint32_t n) = 0;

 protected:
  ~NvStorage() = default;
};

// Emulator only: the simulated turntable that holds the board at a commanded attitude (used by
// the compass swing). A real board has none and passes nullptr.
class Turntable {
 public:
  // Holds heading/pitch/roll in degrees; motion = false returns to the calibration manoeuvre.
  virtual void hold(float heading_deg, float pitch_deg, float roll_deg) = 0;
  virtual void resume_manoeuvre() = 0;

 protected:
  ~Turntable() = default;
};

}  // namespace ahrs::app
