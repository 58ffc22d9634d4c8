// Emulator-only messages (types 0x70-0x7f). A real board does not implement them and answers
// nack unknown_message; Info.capabilities has capability::turntable when they work.
#pragma once
#include <cstdint>

#include "ahrs/protocol/types.hpp"

namespace ahrs::protocol {

namespace msg_type {
inline constexpr MsgType turntable{0x70};
}  // namespace msg_type

// hold: the simulated turntable holds the board at this attitude (degrees, conventions of
// PROTOCOL.md); resume_manoeuvre: back to the calibration manoeuvre (angles ignored). Ack.
struct Turntable {
  static constexpr const char* kName = "turntable";
  static constexpr MsgType kType = msg_type::turntable;
  static constexpr uint8_t kKinds = kAsRequest;
  TurntableMode mode = TurntableMode::hold;
  float heading_deg = 0;  // [0, 360)
  float pitch_deg = 0;    // [-90, 90]
  float roll_deg = 0;     // [-180, 180]
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.mode, "mode");
    v(m.heading_deg, "heading_deg");
    v(m.pitch_deg, "pitch_deg");
    v(m.roll_deg, "roll_deg");
  }
};

}  // namespace ahrs::protocol
