#include "ahrs/link/link_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace ahrs::link {

namespace {
constexpr double kDecay = 0.99;            // per attempt: the loss is that of the last ~100
// The chance that an answering board is judged offline by bad luck, per request. A calibration
// at 1e-2 per byte is some 500 requests: at 1e-4 one in 20 failed for nothing (Regress011 on a
// loaded machine: "no reply to cal_start after 18 attempts"); at 1e-6 one in 2000. The cost is only where the link is lossy: a gone board is judged later there.
constexpr double kFalseOffline = 1e-6;
constexpr size_t kFrameOverhead = 24;      // header, CRC, COBS and delimiters of one frame
constexpr size_t kUnknownReply = 280;      // a reply not seen yet: as long as a frame can be
// Lossy while the decaying count of lost attempts or damaged frames is above this: one event
// stays for some 300 clean attempts (0.99^300 = 0.049).
constexpr double kRecent = 0.05;
}  // namespace

double LinkEstimator::attempt_loss(size_t bytes) const {
  return 1.0 - std::pow(1.0 - std::min(byte_loss_, 0.5), static_cast<double>(bytes));
}

void LinkEstimator::damaged(uint32_t frames) { damage_ += frames; }

bool LinkEstimator::lossy() const { return lost_attempts_ > kRecent || damage_ > kRecent; }

int LinkEstimator::attempts_for(size_t bytes) const {
  const int least = 1 + limits_.retries;
  const double q = attempt_loss(bytes);
  if (q <= 0.0) return least;
  if (q >= 1.0) return std::max(least, limits_.max_attempts);
  const double n = std::ceil(std::log(kFalseOffline) / std::log(q));
  return std::clamp(static_cast<int>(n), least, std::max(least, limits_.max_attempts));
}

Millis LinkEstimator::reply_timeout() const {
  if (srtt_ms_ <= 0.0) return limits_.reply_timeout;
  const auto t = Millis(static_cast<int64_t>(std::ceil(srtt_ms_ + 4.0 * rttvar_ms_)));
  return std::clamp(t, std::min(limits_.min_reply_timeout, limits_.reply_timeout),
                    limits_.reply_timeout);
}

size_t LinkEstimator::expected_reply(proto::MsgType type) const {
  const uint16_t known = reply_bytes_[static_cast<uint8_t>(type)];
  return known != 0 ? known : kUnknownReply;
}

void LinkEstimator::answered(proto::MsgType type, size_t request_bytes, size_t reply_payload,
                             int attempts, double rtt_ms) {
  const size_t bytes = request_bytes + reply_payload + kFrameOverhead;
  reply_bytes_[static_cast<uint8_t>(type)] =
      static_cast<uint16_t>(std::min<size_t>(reply_payload + kFrameOverhead, 0xffff));
  for (int i = 0; i < attempts; ++i) {
    lost_attempts_ = lost_attempts_ * kDecay + (i + 1 < attempts ? 1.0 : 0.0);
    attempts_ = attempts_ * kDecay + 1.0;
    attempt_bytes_ = attempt_bytes_ * kDecay + static_cast<double>(bytes);
    damage_ *= kDecay;
  }
  // An attempt of L bytes is lost with q = 1 - (1 - p)^L: p from the share of attempts lost
  // and their mean size.
  const double q = std::min(0.9, lost_attempts_ / attempts_);
  byte_loss_ = -std::log1p(-q) / (attempt_bytes_ / attempts_);
  if (attempts == 1) {
    if (srtt_ms_ <= 0.0) {
      srtt_ms_ = rtt_ms;
      rttvar_ms_ = rtt_ms / 2.0;
    } else {
      rttvar_ms_ = 0.75 * rttvar_ms_ + 0.25 * std::abs(srtt_ms_ - rtt_ms);
      srtt_ms_ = 0.875 * srtt_ms_ + 0.125 * rtt_ms;
    }
  }
}

}  // namespace ahrs::link
