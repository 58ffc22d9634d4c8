// The board's side of the session rule (PROTOCOL.md "Sessions"), shared by the firmware and the
// tests so both apply exactly the same rule:
//
//  - hello opens a session: its header carries a new random non-zero session id; the board
//    forgets the previous session and its cached reply;
//  - every other request must carry the current session id, else it is refused (bad_session)
//    and not executed: after a reboot, or when another host took over, a host never has a
//    request executed under a session it did not open;
//  - the reply to the last request is cached with the request's (session, seq, CRC). The same
//    request again (a host retry after a lost reply) is answered with the cached bytes and NOT
//    executed again; a different request reusing that seq is refused (sequence_reused);
//  - the host has at most one request outstanding, so one cached reply per session suffices.
//
// Usage on the board, for each decoded request frame f:
//   switch (cache.admit(f)) {
//     case SessionCache::Action::replay: uart.write(cache.reply(), cache.reply_size()); break;
//     case SessionCache::Action::execute:        // or open_session (a hello): run it, then
//       ...encode the reply into out...; cache.store(f, out.bytes, out.size); send it; break;
//     case SessionCache::Action::reject_session: // nack bad_session, not cached
//     case SessionCache::Action::reject_reused:  // nack sequence_reused, not cached
//     case SessionCache::Action::ignore: break;  // not a request
//   }
#pragma once
#include <cstddef>
#include <cstdint>

#include "ahrs/protocol/frame.hpp"

namespace ahrs::protocol {

class SessionCache {
 public:
  enum class Action : uint8_t {
    execute = 0,         // new request in the current session: run it, then store() the reply
    open_session = 1,    // hello for a new session (now current): run it, then store()
    replay = 2,          // repeat of the cached request: send reply() unchanged, do not run
    reject_session = 3,  // no session, wrong session id, or hello with session 0: nack
    reject_reused = 4,   // same session and seq as the cached request, other content: nack
    ignore = 5,          // not a request (kind reply or event): drop it
  };

  [[nodiscard]] Action admit(const Frame& request);

  // Caches the encoded reply (complete frame) to `request`, which admit() accepted. Replaces
  // the previous entry. bad_value when the request is not of the current session;
  // buffer_too_small when n > kMaxEncodedFrame.
  [[nodiscard]] Status store(const Frame& request, const uint8_t* reply, size_t n);

  const uint8_t* reply() const { return reply_; }
  size_t reply_size() const { return reply_size_; }
  uint32_t session() const { return session_; }
  bool has_reply() const { return reply_size_ != 0; }

  // Back to the state at boot: no session, nothing cached.
  void reset();

 private:
  uint32_t session_ = kNoSession;
  uint32_t seq_ = 0;
  uint32_t crc_ = 0;
  size_t reply_size_ = 0;  // 0: nothing cached
  uint8_t reply_[kMaxEncodedFrame] = {};
};

}  // namespace ahrs::protocol
