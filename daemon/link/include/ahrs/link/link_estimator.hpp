// What a board link measures of itself and adapts to (PROTOCOL.md section 8), apart from any
// I/O so that it can be fed and read by itself:
//
//  - the round trip of the requests answered at their first attempt (Karn: a retried request's
//    reply may answer either attempt) sets the reply timeout, srtt + 4 rttvar, between
//    min_reply_timeout and reply_timeout;
//  - the attempts lost per byte sent and received (decaying counts over the last ~100 attempts)
//    set how many attempts a request gets before the board is judged offline: enough that a
//    board that answers is judged offline by bad luck with a chance below 1e-6, at least
//    1 + retries, at most max_attempts;
//  - whether the link is lossy now: attempts lost or frames received damaged (CRC errors, short
//    or oversized frames, garbage) within the last few hundred attempts. Damage is seen before
//    any request has been measured (a calibration's first request right after the hello), and
//    like the loss it fades with clean answers, so one burst of noise does not mark a link for
//    the rest of its life.
//
// A request that got no answer at all is not fed: a board that is gone says nothing about the
// link.
#pragma once
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ahrs/protocol/protocol.hpp"

namespace ahrs::link {

namespace proto = ahrs::protocol;
using Millis = std::chrono::milliseconds;

struct EstimatorLimits {
  Millis reply_timeout{200};     // the most, and the timeout before anything is measured
  Millis min_reply_timeout{20};  // the least, however fast the measured round trip
  int retries = 3;               // a clean link's resends: 1 + retries attempts at least
  int max_attempts = 100;        // the most a lossy link gets
};

class LinkEstimator {
 public:
  explicit LinkEstimator(EstimatorLimits limits = {}) : limits_(limits) {}

  // An answered request of `type`: its request frame's size, the reply's payload size, the
  // attempts it took, and the round trip of its last attempt (used only when that was the
  // first).
  void answered(proto::MsgType type, size_t request_bytes, size_t reply_payload, int attempts,
                double rtt_ms);

  // `frames` frames (or runs of garbage) arrived damaged.
  void damaged(uint32_t frames);
  // Attempts were lost or frames damaged within the last few hundred attempts.
  bool lossy() const;

  // The chance that one attempt of `bytes` bytes (request and reply) is lost.
  double attempt_loss(size_t bytes) const;
  // The attempts a request of `bytes` bytes gets before the board is judged offline.
  int attempts_for(size_t bytes) const;
  // The reply timeout to use now (from the last byte sent).
  Millis reply_timeout() const;
  // The bytes the reply to `type` took last time (frame overhead included), or the longest a
  // frame can be when none was seen yet.
  size_t expected_reply(proto::MsgType type) const;

  double byte_loss() const { return byte_loss_; }  // attempts lost per byte
  double srtt_ms() const { return srtt_ms_; }      // 0: none measured yet
  double rttvar_ms() const { return rttvar_ms_; }
  const EstimatorLimits& limits() const { return limits_; }

 private:
  EstimatorLimits limits_;
  double lost_attempts_ = 0.0;  // decaying counts of attempts, those lost, and their bytes
  double attempts_ = 0.0;
  double attempt_bytes_ = 0.0;
  double byte_loss_ = 0.0;
  double damage_ = 0.0;  // decaying count of damaged frames, per attempt as the loss
  double srtt_ms_ = 0.0;
  double rttvar_ms_ = 0.0;
  std::vector<uint16_t> reply_bytes_ = std::vector<uint16_t>(256, 0);  // last reply by type
};

}  // namespace ahrs::link
