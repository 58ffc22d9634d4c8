// Everything that defines a simulated board: the earth field, the magnetometer's distortion, each
// sensor's sensitivity, range and noise, the calibration manoeuvre, the mount and the turntable.
// The presets (clean, paper, rouv) are documented in firmware/ports/emu/README.md.
#pragma once
#include <cstdint>

namespace ahrs::physics {

// The local geomagnetic field. Inclination is positive when the field points down (northern
// hemisphere); declination is the angle from true to magnetic north, positive east.
struct EarthField {
  float strength_ut = 50.0f;
  float inclination_deg = 70.0f;
  float declination_deg = 0.0f;
};

// How the vehicle distorts the field the magnetometer sees, in µT:
//   D = (I + K)·B_body + bias (+ noise),  K lower-triangular (soft iron), bias = hard iron.
struct Distortion {
  float k[3][3];      // entries above the diagonal must be 0
  float bias_ut[3];
};

// One three-axis sensor: value = counts × scale, clipped at ±full_scale (saturation), with
// Gaussian noise of standard deviation sigma per axis. Units: µT (mag), g (acc), °/s (gyro).
struct AxisModel {
  float scale;       // units per count
  float full_scale;  // ± units; at most 32768 counts (readings clip at ±32767)
  float sigma;       // units, per axis
};

// The calibration manoeuvre (see motion.hpp): heading turns at a constant rate through full
// circles while pitch and roll swing within ±envelope (pitch at most ±80°). 180 covers the full
// sphere of field directions (a hand-held board); 30 is a vehicle that cannot tumble.
struct ManoeuvreConfig {
  float envelope_deg = 180.0f;
  float yaw_period_s = 13.0f;   // one full turn
  float pitch_period_s = 9.1f;  // one pitch cycle
  float roll_period_s = 3.7f;   // one roll turn (full sphere) or swing
};

// The emulator's turntable: a commanded attitude is reached with a smooth (cosine-velocity) slew
// no faster than max_rate_dps per axis, then settles with a damped oscillation of amplitude
// settle_amplitude_deg decaying with time constant settle_tau_s.
struct TurntableConfig {
  float max_rate_dps = 30.0f;
  float settle_amplitude_deg = 0.3f;
  float settle_tau_s = 0.25f;
  float settle_frequency_hz = 1.5f;
};

struct PhysicsConfig {
  char preset[12];  // NUL-terminated preset name ("clean", "paper", "rouv")
  EarthField field;
  Distortion distortion;
  AxisModel mag;
  AxisModel acc;
  AxisModel gyro;
  float temperature_c = 25.0f;
  ManoeuvreConfig manoeuvre;
  // The board turned clockwise (seen from above) on its mount by this angle: its heading reads
  // mount heading + mount_yaw, so a compass swing sees an index error of -mount_yaw.
  float mount_yaw_deg = 0.0f;
  TurntableConfig turntable;
};

enum class ConfigError : uint8_t {
  ok = 0,
  unknown_preset,
  field_strength,   // not in (0, 1000] µT
  inclination,      // not in [-90, 90]°
  declination,      // not in [-180, 180]°
  distortion,       // K not lower-triangular, a diagonal of I + K not positive, or not finite
  mag_sensor,       // scale/full scale/sigma invalid or full scale beyond int16 counts
  acc_sensor,
  gyro_sensor,
  envelope,         // not in (0, 180]°
  manoeuvre_period, // a period not in [1, 3600] s
  mount_yaw,        // not in [-180, 180]°
  turntable,        // rate, amplitude, time constant or frequency out of range
  temperature,      // not in [-40, 85] °C
};

// One sentence naming the offending field (static storage, never null).
const char* config_error_text(ConfigError e);

// Fills out with the named preset ("clean", "paper" or "rouv") for the given field; noise and the
// paper's hard iron are stated relative to the field strength (see README). Manoeuvre, mount and
// turntable take their defaults.
[[nodiscard]] ConfigError physics_preset(const char* name, const EarthField& field,
                                         PhysicsConfig& out);

[[nodiscard]] ConfigError validate(const PhysicsConfig& c);

}  // namespace ahrs::physics
