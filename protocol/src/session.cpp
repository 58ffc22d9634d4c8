#include "ahrs/protocol/session.hpp"

#include "ahrs/protocol/msg_link.hpp"

namespace ahrs::protocol {

void SessionCache::reset() {
  session_ = kNoSession;
  seq_ = 0;
  crc_ = 0;
  reply_size_ = 0;
}

SessionCache::Action SessionCache::admit(const Frame& request) {
  const FrameHeader& h = request.header;
  if (h.kind != Kind::request) return Action::ignore;
  // The cached reply belongs to (session, seq, request CRC); identical bytes are a retry.
  const bool same_slot = reply_size_ != 0 && h.session == session_ && h.seq == seq_;
  if (h.type == msg_type::hello) {
    if (h.session == kNoSession) return Action::reject_session;
    if (same_slot && request.crc == crc_) return Action::replay;
    // Any other hello opens a new session, even with the current id: the old reply must never
    // answer a request of the new session.
    session_ = h.session;
    reply_size_ = 0;
    return Action::open_session;
  }
  if (session_ == kNoSession || h.session != session_) return Action::reject_session;
  if (same_slot) return request.crc == crc_ ? Action::replay : Action::reject_reused;
  return Action::execute;
}

Status SessionCache::store(const Frame& request, const uint8_t* reply, size_t n) {
  if (request.header.kind != Kind::request || request.header.session != session_ ||
      session_ == kNoSession)
    return Status::bad_value;
  if (n > kMaxEncodedFrame || n == 0) return Status::buffer_too_small;
  for (size_t i = 0; i < n; ++i) reply_[i] = reply[i];
  reply_size_ = n;
  seq_ = request.header.seq;
  crc_ = request.crc;
  return Status::ok;
}

}  // namespace ahrs::protocol
