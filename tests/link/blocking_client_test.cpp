// BlockingClient (daemon/link) against the scripted fake board, which runs on a thread of its
// own (the client runs its io_context only inside its calls, as a bench does): a session, a
// reply, an ack's value, a nack and silence as ahrs::Errors (Fault::link) that say what failed, and
// events queued by type until asked for.
#include <gtest/gtest.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/post.hpp>
#include <cstdio>
#include <cstring>
#include <future>
#include <thread>

#include "ahrs/link/blocking_client.hpp"
#include "fake_board.hpp"

namespace link_test {
namespace {

namespace link = ahrs::link;
using std::chrono::milliseconds;

class BlockingClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    thread_ = std::thread([this] { io.run(); });
  }
  void TearDown() override {
    work_.reset();
    io.stop();
    thread_.join();
  }

  link::LinkOptions options() const {
    link::LinkOptions o;
    o.path = board.path();
    o.ping_interval = std::chrono::hours(1);  // no idle pings among the scripted requests
    return o;
  }
  // Runs f on the board's thread and waits for it (the board is not thread-safe).
  template <class F>
  void on_board(F f) {
    std::promise<void> done;
    boost::asio::post(io, [&] {
      f();
      done.set_value();
    });
    done.get_future().wait();
  }
  template <class E>
  void send_event(const E& e, uint32_t session, uint32_t seq) {
    on_board([&] {
      proto::EncodedFrame f;
      ASSERT_EQ(proto::encode_event(e, session, seq, f), proto::Status::ok);
      board.send(f);
    });
  }

  asio::io_context io;
  asio::executor_work_guard<asio::io_context::executor_type> work_{io.get_executor()};
  FakeBoard board{io};
  std::thread thread_;
};

TEST_F(BlockingClientTest, ConnectsAndWaitsForEachReply) {
  link::BlockingClient c(options());
  EXPECT_EQ(std::string(c.connect(10.0).serial), "FAKE-1");
  const auto p1 = c.get<proto::Ping, proto::PingReply>(proto::Ping{});
  const auto p2 = c.get<proto::Ping, proto::PingReply>(proto::Ping{});
  EXPECT_EQ(p1.device_time_us, 1u);  // the fake board counts the pings it answered
  EXPECT_EQ(p2.device_time_us, 2u);
  proto::SetSampleRate rate;
  rate.rate_hz = 50;
  EXPECT_EQ(c.command(rate), 0u);
}

TEST_F(BlockingClientTest, ANackIsALinkErrorNamingTheRequestAndTheCode) {
  on_board([&] {
    board.script([this](const Seen& r) {
      if (r.header.type == proto::msg_type::set_sample_rate)
        board.nack(r, proto::ErrorCode::bad_value);
      else
        board.answer(r);
    });
  });
  link::BlockingClient c(options());
  c.connect(10.0);
  try {
    c.command(proto::SetSampleRate{});
    FAIL() << "a nack was taken for an ack";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::link);
    EXPECT_EQ(e.code(), "nack");
    const std::string want =
        std::string("set_sample_rate: nack ") + proto::error_code_text(proto::ErrorCode::bad_value);
    EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
  }
}

TEST_F(BlockingClientTest, ABoardThatNeverAnswersIsALinkErrorNamingThePort) {
  on_board([&] { board.script([](const Seen&) {}); });
  link::BlockingClient c(options());
  try {
    c.connect(0.6);
    FAIL() << "connected to a board that never answered";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::link);
    EXPECT_NE(std::string(e.what()).find("no answer from " + board.path()), std::string::npos)
        << e.what();
  }
}

TEST_F(BlockingClientTest, EventsWaitInTheQueueUntilAskedForByType) {
  link::BlockingClient c(options());
  c.connect(10.0);
  const uint32_t session = c.link().session();
  proto::Log log;
  std::strcpy(log.text, "first");
  send_event(log, session, 1);
  proto::CalProgress progress;
  progress.dataset_id = 7;
  send_event(progress, session, 2);
  proto::CalProgress got;
  ASSERT_TRUE(c.wait_event(got, 10.0));  // the log ahead of it stays queued
  EXPECT_EQ(got.dataset_id, 7u);
  EXPECT_FALSE(c.wait_event(got, 0.2));  // no second one
  const auto rest = c.take_events();
  ASSERT_EQ(rest.size(), 1u);
  proto::Log back;
  ASSERT_EQ(proto::decode_message(rest[0].frame(), back), proto::Status::ok);
  EXPECT_STREQ(back.text, "first");
  EXPECT_TRUE(c.take_events().empty());
}

// A queue nobody reads keeps the newest events and counts the ones it dropped; a wait for one
// type still finds it behind the others, and again after more arrived and pushed some out.
TEST_F(BlockingClientTest, AFullQueueDropsTheOldestAndCountsThem) {
  link::BlockingClient c(options(), 3);
  c.connect(10.0);
  const uint32_t session = c.link().session();
  proto::Log log;
  for (uint32_t k = 1; k <= 5; ++k) {
    std::snprintf(log.text, sizeof log.text, "log %u", k);
    send_event(log, session, k);
  }
  proto::CalProgress progress;
  progress.dataset_id = 9;
  send_event(progress, session, 6);
  proto::CalProgress got;
  ASSERT_TRUE(c.wait_event(got, 10.0));
  EXPECT_EQ(got.dataset_id, 9u);
  EXPECT_EQ(c.dropped_events(), 3u);  // logs 1 to 3: the queue held 3 when the progress came
  const auto rest = c.take_events();
  ASSERT_EQ(rest.size(), 2u);
  proto::Log back;
  ASSERT_EQ(proto::decode_message(rest[0].frame(), back), proto::Status::ok);
  EXPECT_STREQ(back.text, "log 4");
}

}  // namespace
}  // namespace link_test
