// BoardLink (daemon/link) against a scripted fake board on a pseudo-terminal: PROTOCOL.md
// section 8's outcomes (bad_session, busy, sequence_reused, lost, duplicated and stale replies),
// the offline judgement and its recovery, and the measurements the link adapts to. Every wait
// is for a condition, with a deadline far beyond what the link needs; the only times asserted
// are lower bounds the link itself guarantees (a wait it must not cut short).
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <optional>

#include "ahrs/link/board_link.hpp"
#include "fake_board.hpp"

namespace link_test {
namespace {

namespace link = ahrs::link;
using link::Outcome;
using link::Response;
using proto::ErrorCode;
using std::chrono::milliseconds;
using std::chrono::seconds;

class Recorder final : public link::LinkObserver {
 public:
  struct State {
    link::LinkState state;
    std::string why;
    Clock::time_point at;
  };
  void on_link_state(link::LinkState s, const std::string& why) override {
    states.push_back({s, why, Clock::now()});
  }
  void on_session(const proto::Info&, bool rebooted) override {
    ++sessions;
    if (rebooted) ++reboots;
  }
  void on_event(const proto::Frame&) override {}
  void on_other_board(const proto::Info&, const std::string&) override {}

  std::vector<State> states;
  int sessions = 0;
  int reboots = 0;
};

class BoardLinkTest : public ::testing::Test {
 protected:
  link::LinkOptions options() {
    link::LinkOptions o;
    o.path = board.path();
    o.ping_interval = std::chrono::hours(1);  // no idle pings among the scripted requests
    return o;
  }

  // A reply timeout no stall of a loaded machine reaches, for the tests that count attempts:
  // the adapted one can be 20 ms, and a resend of a reply only late would change the count.
  link::LinkOptions patient() {
    link::LinkOptions o = options();
    o.reply_timeout = seconds(2);
    o.min_reply_timeout = o.reply_timeout;
    return o;
  }

  void open(link::LinkOptions o) {
    link_ = std::make_unique<link::BoardLink>(io, std::move(o), seen);
    link_->start();
    ASSERT_TRUE(until([&] { return link_->online(); })) << link_->last_error();
  }

  // Runs the io_context until pred() holds; false after `limit`.
  template <class Pred>
  bool until(Pred pred, seconds limit = seconds(30)) {
    const auto deadline = Clock::now() + limit;
    while (!pred()) {
      if (Clock::now() > deadline) return false;
      io.run_one_for(milliseconds(50));
    }
    return true;
  }

  Response ping() {
    std::optional<Response> r;
    link_->request(proto::Ping{}, [&r](Response x) { r = std::move(x); });
    EXPECT_TRUE(until([&] { return r.has_value(); })) << "the ping never completed";
    return r.value_or(Response{});
  }

  static uint64_t device_time(const Response& r) {
    proto::PingReply p;
    std::string why;
    EXPECT_TRUE(r.decode(p, &why)) << why;
    return p.device_time_us;
  }

  std::vector<proto::MsgType> types() const {
    std::vector<proto::MsgType> t;
    for (const Seen& s : board.requests()) t.push_back(s.header.type);
    return t;
  }

  void TearDown() override { link_.reset(); }

  // Destroyed in reverse: the link before the board, both before the io_context.
  asio::io_context io;
  FakeBoard board{io};
  Recorder seen;
  std::unique_ptr<link::BoardLink> link_;
};

constexpr proto::MsgType kHello = proto::msg_type::hello;
constexpr proto::MsgType kPing = proto::msg_type::ping;

TEST_F(BoardLinkTest, OpensASessionWithHello) {
  open(patient());
  ASSERT_EQ(board.requests_of(kHello).size(), 1u);
  EXPECT_NE(link_->session(), proto::kNoSession);
  EXPECT_EQ(link_->session(), board.requests_of(kHello)[0].header.session);
  EXPECT_EQ(std::string(link_->info().serial), "FAKE-1");
  EXPECT_EQ(seen.sessions, 1);
  const Response r = ping();
  ASSERT_EQ(r.outcome, Outcome::reply) << r.error;
  EXPECT_EQ(device_time(r), 1u);
  EXPECT_EQ(board.requests_of(kPing)[0].header.session, link_->session());
}

// Not executed by the board: a new session, then the same request as a new one.
TEST_F(BoardLinkTest, BadSessionOpensANewSessionAndSendsTheRequestAgainAsNew) {
  open(patient());
  const uint32_t first = link_->session();
  bool refused = false;
  board.script([&](const Seen& r) {
    if (r.header.type == kPing && !refused) {
      refused = true;
      board.nack(r, ErrorCode::bad_session);
    } else {
      board.answer(r);
    }
  });
  const Response r = ping();
  ASSERT_EQ(r.outcome, Outcome::reply) << r.error;
  ASSERT_EQ(types(), (std::vector<proto::MsgType>{kHello, kPing, kHello, kPing}));
  const std::vector<Seen> pings = board.requests_of(kPing);
  const std::vector<Seen> hellos = board.requests_of(kHello);
  EXPECT_EQ(pings[0].header.session, first);
  EXPECT_NE(hellos[1].header.session, first);
  EXPECT_EQ(pings[1].header.session, hellos[1].header.session);
  EXPECT_EQ(link_->session(), hellos[1].header.session);
  EXPECT_GT(pings[1].header.seq, pings[0].header.seq);
  EXPECT_EQ(link_->stats().nacks, 1u);
  EXPECT_EQ(link_->stats().sessions, 2u);
  EXPECT_TRUE(link_->online());
}

// Once only: a second bad_session goes to the caller, and the link opens a session again.
TEST_F(BoardLinkTest, BadSessionTwiceIsReportedAndASessionIsOpenedAgain) {
  open(patient());
  board.script([&](const Seen& r) {
    if (r.header.type == kPing)
      board.nack(r, ErrorCode::bad_session);
    else
      board.answer(r);
  });
  const Response r = ping();
  ASSERT_EQ(r.outcome, Outcome::nack) << r.error;
  EXPECT_EQ(r.nack.code, ErrorCode::bad_session);
  EXPECT_EQ(board.requests_of(kPing).size(), 2u);
  ASSERT_TRUE(until([&] {
    return board.requests_of(kHello).size() == 3 &&
           link_->session() == board.requests_of(kHello)[2].header.session;
  }));
  EXPECT_TRUE(link_->online());
  EXPECT_EQ(seen.sessions, 3);  // the first, the one the request was sent again in, and this
}

// busy: sent again as a new request after busy_wait, in the same session.
TEST_F(BoardLinkTest, BusyIsSentAgainAsANewRequestAfterBusyWait) {
  link::LinkOptions o = patient();
  o.busy_wait = milliseconds(50);
  open(o);
  int refusals = 0;
  board.script([&](const Seen& r) {
    if (r.header.type == kPing && refusals < 2) {
      ++refusals;
      board.nack(r, ErrorCode::busy);
    } else {
      board.answer(r);
    }
  });
  const Response r = ping();
  ASSERT_EQ(r.outcome, Outcome::reply) << r.error;
  const std::vector<Seen> pings = board.requests_of(kPing);
  ASSERT_EQ(pings.size(), 3u);
  for (size_t i = 1; i < pings.size(); ++i) {
    EXPECT_GT(pings[i].header.seq, pings[i - 1].header.seq);
    EXPECT_EQ(pings[i].header.session, pings[0].header.session);
    EXPECT_GE(pings[i].at - pings[i - 1].at, o.busy_wait);
  }
  EXPECT_EQ(board.requests_of(kHello).size(), 1u);
  EXPECT_EQ(link_->stats().nacks, 2u);
}

// A board busy for longer than busy_limit: the caller gets the busy nack after at most one
// resend per busy_wait within busy_limit, and nothing is sent after it. (Counted, not timed: the
// board's receive times carry the scheduling delays of a loaded machine, 470 ms against the
// 400 ms limit once under the sanitizers, while the link decides on its own clock.)
TEST_F(BoardLinkTest, BusyForLongerThanBusyLimitIsReported) {
  link::LinkOptions o = patient();
  o.busy_wait = milliseconds(50);
  o.busy_limit = milliseconds(400);
  open(o);
  board.script([&](const Seen& r) {
    if (r.header.type == kPing)
      board.nack(r, ErrorCode::busy);
    else
      board.answer(r);
  });
  const Response r = ping();
  ASSERT_EQ(r.outcome, Outcome::nack) << r.error;
  EXPECT_EQ(r.nack.code, ErrorCode::busy);
  const std::vector<Seen> pings = board.requests_of(kPing);
  ASSERT_GE(pings.size(), 2u);
  EXPECT_LE(pings.size(), 8u);  // at most one per busy_wait within busy_limit
  for (size_t i = 1; i < pings.size(); ++i) EXPECT_GE(pings[i].at - pings[i - 1].at, o.busy_wait);
  until([] { return false; }, seconds(1));  // a resend still pending would arrive meanwhile
  EXPECT_EQ(board.requests_of(kPing).size(), pings.size());
}

// sequence_reused: sent again with the next seq, same session, no new hello; only once.
TEST_F(BoardLinkTest, SequenceReusedIsSentAgainWithTheNextSeqOnce) {
  open(patient());
  int refusals = 0;
  int refuse = 1;
  board.script([&](const Seen& r) {
    if (r.header.type == kPing && refusals < refuse) {
      ++refusals;
      board.nack(r, ErrorCode::sequence_reused);
    } else {
      board.answer(r);
    }
  });
  Response r = ping();
  ASSERT_EQ(r.outcome, Outcome::reply) << r.error;
  std::vector<Seen> pings = board.requests_of(kPing);
  ASSERT_EQ(pings.size(), 2u);
  EXPECT_EQ(pings[1].header.seq, pings[0].header.seq + 1);
  EXPECT_EQ(pings[1].header.session, pings[0].header.session);
  EXPECT_EQ(board.requests_of(kHello).size(), 1u);

  refusals = 0;
  refuse = 2;
  r = ping();
  ASSERT_EQ(r.outcome, Outcome::nack) << r.error;
  EXPECT_EQ(r.nack.code, ErrorCode::sequence_reused);
  EXPECT_EQ(board.requests_of(kPing).size(), 4u);
  EXPECT_TRUE(link_->online());
}

// Lost replies: after the reply timeout the same bytes again (same seq), a 0x00 before each.
TEST_F(BoardLinkTest, ALostReplyIsResentWithTheSameBytesAfterTheTimeout) {
  link::LinkOptions o = options();
  o.reply_timeout = milliseconds(500);  // a stall of the machine beyond it only adds a resend
  o.min_reply_timeout = o.reply_timeout;
  open(o);
  int dropped = 0;
  board.script([&](const Seen& r) {
    if (r.header.type == kPing && dropped < 2)
      ++dropped;  // the reply is lost
    else
      board.answer(r);
  });
  const uint32_t empty_before = board.decoder().empty_frames;
  const Response r = ping();
  ASSERT_EQ(r.outcome, Outcome::reply) << r.error;
  EXPECT_EQ(device_time(r), 1u);
  const std::vector<Seen> pings = board.requests_of(kPing);
  ASSERT_GE(pings.size(), 3u);
  for (const Seen& p : pings) {
    EXPECT_EQ(p.header.seq, pings[0].header.seq);
    EXPECT_EQ(p.header.session, pings[0].header.session);
    EXPECT_EQ(p.crc, pings[0].crc);
    EXPECT_EQ(p.payload, pings[0].payload);
  }
  EXPECT_GE(pings[1].at - pings[0].at, o.min_reply_timeout);
  EXPECT_GE(pings[2].at - pings[1].at, o.min_reply_timeout);
  // The 0x00 before each resend.
  EXPECT_EQ(board.decoder().empty_frames, empty_before + pings.size() - 1);
  EXPECT_EQ(link_->stats().retries, pings.size() - 1);
  EXPECT_EQ(link_->stats().timeouts, 0u);
  EXPECT_TRUE(link_->online());
}

// A reply that arrives twice completes its request once; the copy is counted as stale and does
// not answer the next request.
TEST_F(BoardLinkTest, ADuplicatedReplyIsIgnored) {
  open(patient());
  bool twice = true;
  board.script([&](const Seen& r) {
    board.answer(r);
    if (r.header.type == kPing && twice) {
      twice = false;
      board.ping_reply(r.header, 1000);  // the same request's reply again
    }
  });
  int calls = 0;
  std::optional<Response> first;
  link_->request(proto::Ping{}, [&](Response x) {
    ++calls;
    first = std::move(x);
  });
  ASSERT_TRUE(until([&] { return first.has_value() && link_->stats().stale_replies == 1; }));
  ASSERT_EQ(first->outcome, Outcome::reply) << first->error;
  EXPECT_EQ(device_time(*first), 1u);
  const Response second = ping();
  ASSERT_EQ(second.outcome, Outcome::reply) << second.error;
  EXPECT_EQ(device_time(second), 2u);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(link_->stats().stale_replies, 1u);
  EXPECT_EQ(link_->stats().requests, 3u);  // hello and the two pings
}

// A reply to an older seq (or to another session) in front of the right one is ignored.
TEST_F(BoardLinkTest, AReplyToAnOlderSeqOrAnotherSessionIsIgnored) {
  open(patient());
  ASSERT_EQ(ping().outcome, Outcome::reply);
  const proto::FrameHeader older = board.requests_of(kPing)[0].header;
  board.script([&](const Seen& r) {
    if (r.header.type == kPing) {
      board.ping_reply(older, 777);
      proto::FrameHeader other = r.header;
      other.session ^= 0x5a5a5a5a;
      board.ping_reply(other, 888);
    }
    board.answer(r);
  });
  const Response r = ping();
  ASSERT_EQ(r.outcome, Outcome::reply) << r.error;
  EXPECT_EQ(device_time(r), 2u);
  EXPECT_EQ(link_->stats().stale_replies, 2u);
  EXPECT_EQ(board.requests_of(kPing).size(), 2u);  // no resend: the right reply came in time
}

// No reply at all: offline only after the attempts AND the clean link's budget (4 x 200 ms
// since the first attempt), however short the timeout adapted to a fast board; then hello with
// a new session id every hello_interval, and online again when the board answers.
TEST_F(BoardLinkTest, OfflineOnlyAfterTheWholeBudgetAndOnlineAgainWhenTheBoardAnswers) {
  link::LinkOptions o = options();
  o.hello_interval = milliseconds(100);
  open(o);
  for (int i = 0; i < 8; ++i) ASSERT_EQ(ping().outcome, Outcome::reply);
  const size_t answered = board.requests_of(kPing).size();
  bool mute = true;
  board.script([&](const Seen& r) {
    if (!mute) board.answer(r);
  });
  const auto t0 = Clock::now();
  const Response r = ping();
  const auto t1 = Clock::now();
  ASSERT_EQ(r.outcome, Outcome::offline) << r.error;
  EXPECT_NE(r.error.find("no reply to ping"), std::string::npos) << r.error;
  const auto budget = o.reply_timeout * (o.retries + 1);
  EXPECT_GE(t1 - t0, budget);
  ASSERT_FALSE(seen.states.empty());
  EXPECT_EQ(seen.states.back().state, link::LinkState::offline);
  EXPECT_GE(seen.states.back().at - t0, budget);
  EXPECT_EQ(link_->state(), link::LinkState::offline);
  const std::vector<Seen> pings = board.requests_of(kPing);
  ASSERT_GE(pings.size() - answered, static_cast<size_t>(o.retries + 1));
  for (size_t i = answered; i < pings.size(); ++i)
    EXPECT_EQ(pings[i].header.seq, pings[answered].header.seq);
  EXPECT_EQ(link_->stats().timeouts, 1u);
  EXPECT_EQ(link_->stats().went_offline, 1u);

  // Offline, a request fails at once; the link keeps proposing new sessions.
  const Response refused = ping();
  EXPECT_EQ(refused.outcome, Outcome::offline);
  ASSERT_TRUE(until([&] { return board.requests_of(kHello).size() >= 3; }));
  const std::vector<Seen> hellos = board.requests_of(kHello);
  EXPECT_NE(hellos[1].header.session, hellos[0].header.session);
  EXPECT_NE(hellos[2].header.session, hellos[1].header.session);

  mute = false;
  ASSERT_TRUE(until([&] { return link_->online(); })) << link_->last_error();
  EXPECT_EQ(link_->session(), board.requests_of(kHello).back().header.session);
  EXPECT_EQ(link_->stats().sessions, 2u);
  EXPECT_EQ(seen.sessions, 2);
  EXPECT_EQ(seen.reboots, 0);
  const Response back = ping();
  ASSERT_EQ(back.outcome, Outcome::reply) << back.error;
  EXPECT_EQ(link_->stats().went_offline, 1u);
}

// On a clean link the link measures its round trip and no loss: the clean link's 4 attempts
// and a timeout between min_reply_timeout and reply_timeout.
TEST_F(BoardLinkTest, ACleanLinkMeasuresItsRoundTripAndNoLoss) {
  link::LinkOptions o = options();
  open(o);
  EXPECT_EQ(link_->attempts_for(300), o.retries + 1);
  for (int i = 0; i < 10; ++i) ASSERT_EQ(ping().outcome, Outcome::reply);
  const link::LinkStats& s = link_->stats();
  EXPECT_EQ(s.byte_loss, 0.0);
  EXPECT_EQ(link_->attempt_loss(300), 0.0);
  EXPECT_EQ(link_->attempts_for(300), o.retries + 1);
  EXPECT_GT(s.srtt_ms, 0.0);
  EXPECT_GE(link_->reply_timeout_now(), o.min_reply_timeout);
  EXPECT_LE(link_->reply_timeout_now(), o.reply_timeout);
  EXPECT_EQ(s.reply_timeout_ms, static_cast<double>(link_->reply_timeout_now().count()));
}

// A link that loses half the attempts: the measured loss per byte rises, a longer exchange (a
// larger dataset chunk) is more likely lost than a short one, a request gets more attempts
// before the board is judged offline, and the round trip of retried requests is not measured
// (a reply may answer either attempt).
TEST_F(BoardLinkTest, MeasuredLossRaisesTheAttemptsAndLeavesTheRoundTripAlone) {
  link::LinkOptions o = options();
  open(o);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(ping().outcome, Outcome::reply);
  const double srtt = link_->stats().srtt_ms;
  ASSERT_GT(srtt, 0.0);
  uint32_t last_seq = 0;
  board.script([&](const Seen& r) {
    if (r.header.type == kPing && r.header.seq != last_seq) {
      last_seq = r.header.seq;  // every request's first attempt is lost
      return;
    }
    board.answer(r);
  });
  for (int i = 0; i < 10; ++i) {
    const Response r = ping();
    ASSERT_EQ(r.outcome, Outcome::reply) << i << ": " << r.error;
  }
  const link::LinkStats& s = link_->stats();
  EXPECT_GE(s.retries, 10u);
  EXPECT_GT(s.byte_loss, 0.0);
  EXPECT_GT(link_->attempt_loss(100), 0.0);
  EXPECT_LT(link_->attempt_loss(100), link_->attempt_loss(1000));
  EXPECT_GT(link_->attempts_for(100), o.retries + 1);
  EXPECT_GE(link_->attempts_for(1000), link_->attempts_for(100));
  EXPECT_LE(link_->attempts_for(1000), o.max_attempts);
  EXPECT_EQ(s.srtt_ms, srtt);
  EXPECT_TRUE(link_->online());
}

// On a link that has lost replies, a request whose attempts are spent is still resent until
// lossy_budget has passed: at 1e-2 per byte a calibration's cal_start was given up after its
// 18 attempts (1.5 s) with the board answering, because the loss measured on the requests
// that got through was lower than the loss of its long frame.
TEST_F(BoardLinkTest, ALossyLinkResendsUntilItsBudgetBeforeOffline) {
  link::LinkOptions o = options();
  o.reply_timeout = milliseconds(100);
  o.min_reply_timeout = o.reply_timeout;
  o.max_attempts = 6;  // the measured loss asks for no more than this
  open(o);
  uint32_t last_seq = 0;
  int drop = 1;  // each request's first attempt lost: the link measures a loss
  int dropped = 0;
  board.script([&](const Seen& r) {
    if (r.header.type == kPing && r.header.seq != last_seq) {
      last_seq = r.header.seq;
      dropped = 0;
    }
    if (r.header.type == kPing && dropped < drop) {
      ++dropped;
      return;
    }
    board.answer(r);
  });
  for (int i = 0; i < 6; ++i) ASSERT_EQ(ping().outcome, Outcome::reply) << i;
  ASSERT_GT(link_->stats().byte_loss, 0.0);
  ASSERT_EQ(link_->attempts_for(1000), o.max_attempts);
  // Nine attempts lost, three more than the attempts allow and over 900 ms, less than 5 s.
  drop = 9;
  const auto t0 = Clock::now();
  const Response r = ping();
  EXPECT_EQ(r.outcome, Outcome::reply) << r.error;
  EXPECT_GE(Clock::now() - t0, milliseconds(900));
  EXPECT_EQ(link_->stats().went_offline, 0u);
  EXPECT_TRUE(link_->online());
}

// Damaged frames make the link lossy before any request was measured (a request then gets
// lossy_budget), and only for a while: after a few hundred clean answers a board that stops
// answering is judged offline within the clean link's budget again, not lossy_budget.
TEST_F(BoardLinkTest, DamagedFramesMakeTheLinkLossyOnlyUntilCleanAnswersFadeThem) {
  link::LinkOptions o = options();
  o.reply_timeout = milliseconds(100);
  o.min_reply_timeout = o.reply_timeout;
  o.lossy_budget = seconds(4);
  open(o);
  EXPECT_FALSE(link_->lossy());
  board.send_bytes({0x05, 0x11, 0x22, 0x33, 0x44, 0x00});  // a frame cut short
  ASSERT_TRUE(until([&] { return link_->stats().decoder.short_frames > 0; }));
  EXPECT_TRUE(link_->lossy());
  for (int i = 0; i < 400; ++i) ASSERT_EQ(ping().outcome, Outcome::reply) << i;
  EXPECT_FALSE(link_->lossy());

  board.script([](const Seen&) {});  // the board stops answering
  const auto t0 = Clock::now();
  const Response r = ping();
  EXPECT_EQ(r.outcome, Outcome::offline) << r.error;
  EXPECT_GE(Clock::now() - t0, o.reply_timeout * (o.retries + 1));
  EXPECT_LT(Clock::now() - t0, o.lossy_budget);
}

}  // namespace
}  // namespace link_test
