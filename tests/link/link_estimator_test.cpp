// LinkEstimator on its own, fed by hand: the reply timeout from the round trip (Karn's rule,
// the floor and the ceiling), the attempts from the measured loss (the 1e-6 chance of a false
// offline, the clean link's least, max_attempts), and the reply sizes it remembers.
#include <gtest/gtest.h>

#include <cmath>

#include "ahrs/link/link_estimator.hpp"

namespace link_test {
namespace {

using ahrs::link::EstimatorLimits;
using ahrs::link::LinkEstimator;
using ahrs::link::Millis;
namespace proto = ahrs::protocol;

constexpr proto::MsgType kPing = proto::msg_type::ping;

TEST(LinkEstimator, BeforeAnyAnswerItUsesTheCleanLinksFigures) {
  const LinkEstimator e;
  EXPECT_EQ(e.reply_timeout(), Millis(200));
  EXPECT_EQ(e.attempts_for(300), 4);
  EXPECT_EQ(e.attempt_loss(300), 0.0);
  EXPECT_EQ(e.srtt_ms(), 0.0);
  EXPECT_EQ(e.expected_reply(kPing), 280u);  // not seen yet: the longest frame
}

TEST(LinkEstimator, TheTimeoutFollowsTheRoundTripOfFirstAttempts) {
  LinkEstimator e;
  e.answered(kPing, 30, 8, 1, 10.0);
  EXPECT_EQ(e.srtt_ms(), 10.0);
  EXPECT_EQ(e.rttvar_ms(), 5.0);
  EXPECT_EQ(e.reply_timeout(), Millis(30));  // srtt + 4 rttvar
  EXPECT_EQ(e.expected_reply(kPing), 8u + 24u);  // the payload and a frame's overhead
  e.answered(kPing, 30, 8, 1, 2.0);
  EXPECT_DOUBLE_EQ(e.rttvar_ms(), 0.75 * 5.0 + 0.25 * 8.0);
  EXPECT_DOUBLE_EQ(e.srtt_ms(), 0.875 * 10.0 + 0.125 * 2.0);
  EXPECT_EQ(e.reply_timeout(), Millis(static_cast<int>(std::ceil(9.0 + 4 * 5.75))));
  // Karn: a retried request's reply may answer either attempt; its round trip is not used.
  e.answered(kPing, 30, 8, 2, 1000.0);
  EXPECT_DOUBLE_EQ(e.srtt_ms(), 9.0);
}

TEST(LinkEstimator, TheTimeoutStaysBetweenItsFloorAndCeiling) {
  LinkEstimator fast;
  for (int i = 0; i < 50; ++i) fast.answered(kPing, 30, 8, 1, 0.5);
  EXPECT_EQ(fast.reply_timeout(), Millis(20));
  LinkEstimator slow;
  for (int i = 0; i < 50; ++i) slow.answered(kPing, 30, 8, 1, 900.0);
  EXPECT_EQ(slow.reply_timeout(), Millis(200));
  EstimatorLimits l;
  l.reply_timeout = Millis(500);
  l.min_reply_timeout = Millis(100);
  LinkEstimator custom(l);
  custom.answered(kPing, 30, 8, 1, 1.0);
  EXPECT_EQ(custom.reply_timeout(), Millis(100));
}

// Enough attempts that an answering board is judged offline by bad luck with a chance below
// 1e-6, and no more: one attempt fewer would leave a chance at or above it. 1e-6 because a
// calibration on a lossy link is some 500 requests: at 1e-4 one calibration in 20 failed.
TEST(LinkEstimator, MeasuredLossGivesJustEnoughAttempts) {
  LinkEstimator e;
  for (int i = 0; i < 20; ++i) e.answered(kPing, 30, 8, i % 2 == 0 ? 2 : 1, 1.0);
  ASSERT_GT(e.byte_loss(), 0.0);
  for (size_t bytes : {60u, 100u, 150u}) {  // below max_attempts
    const double q = e.attempt_loss(bytes);
    const int n = e.attempts_for(bytes);
    ASSERT_GT(n, 4) << bytes;
    EXPECT_LT(std::pow(q, n), 1e-6) << bytes;
    EXPECT_GE(std::pow(q, n - 1), 1e-6) << bytes;
  }
  // A longer exchange (a larger dataset chunk) is more likely lost and gets more attempts.
  EXPECT_LT(e.attempt_loss(60), e.attempt_loss(600));
  EXPECT_LT(e.attempts_for(60), e.attempts_for(600));
}

TEST(LinkEstimator, AttemptsStayBetweenTheCleanLinksAndMaxAttempts) {
  LinkEstimator e;
  for (int i = 0; i < 20; ++i) e.answered(kPing, 30, 8, 30, 1.0);  // almost every attempt lost
  EXPECT_EQ(e.attempts_for(100000), 100);
  EstimatorLimits l;
  l.retries = 9;
  LinkEstimator clean(l);
  clean.answered(kPing, 30, 8, 1, 1.0);
  EXPECT_EQ(clean.attempts_for(300), 10);
}

// The loss is that of the recent attempts: clean answers after a lossy spell bring it down.
TEST(LinkEstimator, LossDecaysWithCleanAnswers) {
  LinkEstimator e;
  for (int i = 0; i < 10; ++i) e.answered(kPing, 30, 8, 3, 1.0);
  double before = e.byte_loss();
  for (int i = 0; i < 500; ++i) {
    e.answered(kPing, 30, 8, 1, 1.0);
    ASSERT_LT(e.byte_loss(), before) << i;
    before = e.byte_loss();
  }
  EXPECT_EQ(e.attempts_for(62), 4);
}

// Clean first-attempt pings answered until the link is no longer lossy (at most 1000).
int clean_answers_until_not_lossy(LinkEstimator& e) {
  int clean = 0;
  while (e.lossy() && clean < 1000) {
    e.answered(kPing, 30, 8, 1, 1.0);
    ++clean;
  }
  return clean;
}

// Lossy (a request gets lossy_budget before offline) while attempts were lost or frames damaged
// lately, not for the rest of the link's life: some 300 clean answers fade one event.
TEST(LinkEstimator, DamageMakesItLossyUntilCleanAnswersFadeIt) {
  LinkEstimator e;
  EXPECT_FALSE(e.lossy());
  e.damaged(1);
  EXPECT_TRUE(e.lossy());
  EXPECT_EQ(e.byte_loss(), 0.0);  // damage is no measured loss: the attempts stay the clean's
  EXPECT_EQ(e.attempts_for(300), 4);
  const int clean = clean_answers_until_not_lossy(e);
  EXPECT_GT(clean, 250);
  EXPECT_LT(clean, 350);
}

TEST(LinkEstimator, LostAttemptsMakeItLossyUntilCleanAnswersFadeThem) {
  LinkEstimator e;
  e.answered(kPing, 30, 8, 1, 1.0);
  EXPECT_FALSE(e.lossy());
  e.answered(kPing, 30, 8, 2, 1.0);
  EXPECT_TRUE(e.lossy());
  const int clean = clean_answers_until_not_lossy(e);
  EXPECT_GT(clean, 250);
  EXPECT_LT(clean, 350);
}

}  // namespace
}  // namespace link_test
