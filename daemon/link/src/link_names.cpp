// The link's vocabulary outside BoardLink itself: state and outcome names, a Response's frame,
// session ids.
#include <random>

#include "ahrs/link/board_link.hpp"

namespace ahrs::link {

const char* state_name(LinkState s) {
  switch (s) {
    case LinkState::closed: return "closed";
    case LinkState::connecting: return "connecting";
    case LinkState::online: return "online";
    case LinkState::offline: return "offline";
    case LinkState::stopped: return "stopped";
  }
  return "unknown";
}

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::reply: return "reply";
    case Outcome::nack: return "nack";
    case Outcome::offline: return "offline";
    case Outcome::closed: return "closed";
    case Outcome::stopped: return "stopped";
    case Outcome::error: return "error";
  }
  return "unknown";
}

proto::Frame frame_of(const proto::FrameHeader& header, const std::vector<uint8_t>& payload) {
  proto::Frame f;
  f.header = header;
  f.payload = payload.data();
  f.payload_size = payload.size();
  return f;
}

proto::Frame Response::frame() const { return frame_of(header, payload); }

uint32_t random_session_id() {
  static std::random_device device;
  uint32_t id = 0;
  while (id == proto::kNoSession) id = device();
  return id;
}

}  // namespace ahrs::link
