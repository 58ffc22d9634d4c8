// The session rule (PROTOCOL.md section 6) with SessionCache, as a board applies it: a repeated
// request is answered from the cache and never executed twice, a new session never gets a stale
// reply, requests outside the current session are refused.
#include <gtest/gtest.h>

#include <vector>

#include "test_util.hpp"

namespace ahrs::protocol {
namespace {

using test::bytes_of;

// A minimal board: decodes request frames, applies the session rule, executes cal_start
// (counting runs) and ping, and answers; what it sends is recorded frame by frame.
class MiniBoard {
 public:
  int runs = 0;        // cal_start executions
  int executions = 0;  // every executed request
  uint32_t next_dataset = 100;
  std::vector<std::vector<uint8_t>> sent;

  void receive(const std::vector<uint8_t>& bytes) {
    for (uint8_t b : bytes)
      if (decoder_.feed(b) == FeedResult::frame) handle(decoder_.frame());
  }

 private:
  void handle(const Frame& f) {
    EncodedFrame out;
    switch (cache_.admit(f)) {
      case SessionCache::Action::replay:
        sent.emplace_back(cache_.reply(), cache_.reply() + cache_.reply_size());
        return;
      case SessionCache::Action::reject_session:
        return send_nack(f, ErrorCode::bad_session, cache_.session());
      case SessionCache::Action::reject_reused:
        return send_nack(f, ErrorCode::sequence_reused, 0);
      case SessionCache::Action::ignore:
        return;
      case SessionCache::Action::open_session:
      case SessionCache::Action::execute:
        break;
    }
    ++executions;
    Status s = Status::unknown_message;
    if (frame_is<Hello>(f.header)) {
      Info info;
      info.boot_id = 0x5555;
      s = encode_reply(info, f.header, out);
    } else if (frame_is<CalStart>(f.header)) {
      ++runs;
      Ack a;
      a.request_type = msg_type::cal_start;
      a.value = next_dataset++;
      s = encode_reply(a, f.header, out);
    } else if (frame_is<Ping>(f.header)) {
      PingReply p;
      p.device_time_us = 1000u * static_cast<uint64_t>(executions);  // changes every time
      s = encode_reply(p, f.header, out);
    }
    ASSERT_EQ(s, Status::ok);
    ASSERT_EQ(cache_.store(f, out.bytes, out.size), Status::ok);
    sent.push_back(bytes_of(out));
  }
  void send_nack(const Frame& f, ErrorCode code, uint32_t detail) {
    Nack n;
    n.request_type = f.header.type;
    n.code = code;
    n.detail = detail;
    EncodedFrame out;
    ASSERT_EQ(encode_reply(n, f.header, out), Status::ok);
    sent.push_back(bytes_of(out));
  }
  FrameDecoder decoder_;
  SessionCache cache_;
};

template <class M>
std::vector<uint8_t> request(const M& m, uint32_t session, uint32_t seq) {
  EncodedFrame f;
  EXPECT_EQ(encode_request(m, session, seq, f), Status::ok);
  return bytes_of(f);
}

// Decodes the one frame in bytes as M (fails the test otherwise).
template <class M>
M reply_as(const std::vector<uint8_t>& bytes, FrameHeader* h = nullptr) {
  FrameDecoder d;
  M m{};
  int frames = 0;
  for (uint8_t b : bytes)
    if (d.feed(b) == FeedResult::frame) {
      ++frames;
      EXPECT_EQ(decode_message(d.frame(), m), Status::ok) << M::kName;
      if (h != nullptr) *h = d.frame().header;
    }
  EXPECT_EQ(frames, 1);
  return m;
}

CalStart start(uint64_t seed) {
  CalStart c;
  c.seed = seed;
  return c;
}

TEST(Session, RepeatedRequestIsAnsweredFromTheCacheAndNotExecutedTwice) {
  MiniBoard board;
  board.receive(request(Hello{}, 0x1111, 1));
  const std::vector<uint8_t> cal = request(start(42), 0x1111, 2);
  board.receive(cal);
  board.receive(cal);  // the host's retry after a lost reply
  board.receive(cal);
  EXPECT_EQ(board.runs, 1);
  ASSERT_EQ(board.sent.size(), 4u);
  EXPECT_EQ(board.sent[2], board.sent[1]);
  EXPECT_EQ(board.sent[3], board.sent[1]);
  EXPECT_EQ(reply_as<Ack>(board.sent[1]).value, 100u);
  // The next request is new and is executed.
  board.receive(request(start(43), 0x1111, 3));
  EXPECT_EQ(board.runs, 2);
  EXPECT_EQ(reply_as<Ack>(board.sent.back()).value, 101u);
}

TEST(Session, ReplayIsByteIdenticalEvenWhenTheAnswerWouldChange) {
  MiniBoard board;
  board.receive(request(Hello{}, 0x2222, 1));
  const std::vector<uint8_t> ping = request(Ping{}, 0x2222, 2);
  board.receive(ping);
  board.receive(ping);
  EXPECT_EQ(board.executions, 2);  // hello + ping
  EXPECT_EQ(board.sent[1], board.sent[2]);
  board.receive(request(Ping{}, 0x2222, 3));
  EXPECT_NE(reply_as<PingReply>(board.sent[3]).device_time_us,
            reply_as<PingReply>(board.sent[1]).device_time_us);
}

TEST(Session, NewSessionNeverGetsAStaleReply) {
  MiniBoard board;
  board.receive(request(Hello{}, 0xaaaa, 1));
  board.receive(request(start(1), 0xaaaa, 2));
  ASSERT_EQ(board.runs, 1);
  // Another host (or the same after a restart) opens a session and, by chance, uses the same
  // seq and the same request bytes except for the session id.
  board.receive(request(Hello{}, 0xbbbb, 1));
  board.receive(request(start(1), 0xbbbb, 2));
  EXPECT_EQ(board.runs, 2);
  FrameHeader h;
  EXPECT_EQ(reply_as<Ack>(board.sent.back(), &h).value, 101u);
  EXPECT_EQ(h.session, 0xbbbbu);
  // Even re-opening with the same id empties the cache: a fresh hello (other seq) is a new
  // session, and the old cal_start bytes then execute again instead of replaying.
  board.receive(request(Hello{}, 0xbbbb, 7));
  board.receive(request(start(1), 0xbbbb, 2));
  EXPECT_EQ(board.runs, 3);
}

TEST(Session, RequestsOfAnOldSessionAreRefusedAndNotExecuted) {
  MiniBoard board;
  board.receive(request(Hello{}, 0xaaaa, 1));
  board.receive(request(Hello{}, 0xbbbb, 1));
  board.receive(request(start(1), 0xaaaa, 2));
  EXPECT_EQ(board.runs, 0);
  const Nack n = reply_as<Nack>(board.sent.back());
  EXPECT_EQ(n.code, ErrorCode::bad_session);
  EXPECT_EQ(n.request_type, msg_type::cal_start);
  EXPECT_EQ(n.detail, 0xbbbbu);
}

TEST(Session, NothingIsExecutedBeforeHelloOrWithSessionZero) {
  MiniBoard board;
  board.receive(request(start(1), 0x1234, 1));  // e.g. after a board reboot
  board.receive(request(Ping{}, 0, 2));
  board.receive(request(Hello{}, 0, 3));  // session 0 cannot be opened
  EXPECT_EQ(board.executions, 0);
  ASSERT_EQ(board.sent.size(), 3u);
  for (const auto& s : board.sent) EXPECT_EQ(reply_as<Nack>(s).code, ErrorCode::bad_session);
}

TEST(Session, SameSeqWithOtherContentIsRefused) {
  MiniBoard board;
  board.receive(request(Hello{}, 0x3333, 1));
  board.receive(request(start(1), 0x3333, 2));
  board.receive(request(start(2), 0x3333, 2));  // host bug: seq reused for another request
  EXPECT_EQ(board.runs, 1);
  EXPECT_EQ(reply_as<Nack>(board.sent.back()).code, ErrorCode::sequence_reused);
  // The cached reply is still the one for seq 2, and a retry of the original still replays.
  board.receive(request(start(1), 0x3333, 2));
  EXPECT_EQ(board.runs, 1);
  EXPECT_EQ(board.sent.back(), board.sent[1]);
}

TEST(Session, RepeatedHelloIsAnsweredFromTheCacheWithoutReopening) {
  MiniBoard board;
  const std::vector<uint8_t> hello = request(Hello{}, 0x4444, 1);
  board.receive(hello);
  board.receive(hello);
  EXPECT_EQ(board.executions, 1);
  EXPECT_EQ(board.sent[0], board.sent[1]);
  // The session is still open: a request in it executes.
  board.receive(request(start(5), 0x4444, 2));
  EXPECT_EQ(board.runs, 1);
  // Once another request was answered, the same hello bytes are a new hello (the cache holds
  // seq 2 now): the session is opened afresh. A serial line never reorders bytes, so a host
  // retry of a hello can only arrive before the host's next request.
  board.receive(hello);
  EXPECT_EQ(board.executions, 3);
}

TEST(SessionCache, IgnoresRepliesAndEventsAndGuardsStore) {
  SessionCache c;
  Frame f;
  f.header.kind = Kind::reply;
  f.header.session = 1;
  EXPECT_EQ(c.admit(f), SessionCache::Action::ignore);
  f.header.kind = Kind::event;
  EXPECT_EQ(c.admit(f), SessionCache::Action::ignore);
  f.header.kind = Kind::request;
  f.header.type = msg_type::hello;
  EXPECT_EQ(c.admit(f), SessionCache::Action::open_session);
  EXPECT_EQ(c.session(), 1u);
  EXPECT_FALSE(c.has_reply());
  const uint8_t reply[3] = {1, 2, 0};
  Frame other = f;
  other.header.session = 2;
  EXPECT_EQ(c.store(other, reply, 3), Status::bad_value);
  EXPECT_EQ(c.store(f, reply, 0), Status::buffer_too_small);
  EXPECT_EQ(c.store(f, reply, kMaxEncodedFrame + 1), Status::buffer_too_small);
  EXPECT_EQ(c.store(f, reply, 3), Status::ok);
  EXPECT_EQ(c.reply_size(), 3u);
  EXPECT_EQ(c.admit(f), SessionCache::Action::replay);
  c.reset();
  EXPECT_EQ(c.session(), kNoSession);
  EXPECT_FALSE(c.has_reply());
  f.header.type = msg_type::ping;
  EXPECT_EQ(c.admit(f), SessionCache::Action::reject_session);
}

}  // namespace
}  // namespace ahrs::protocol
