#include "fake_board.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <boost/asio/write.hpp>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace link_test {

FakeBoard::FakeBoard(asio::io_context& io) : stream_(io) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
    throw std::runtime_error("fake board: cannot open a pseudo-terminal");
  slave_path_ = ::ptsname(master_);
  slave_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  termios t{};
  if (slave_ < 0 || ::tcgetattr(slave_, &t) != 0)
    throw std::runtime_error("fake board: cannot open " + slave_path_);
  ::cfmakeraw(&t);  // no echo or line editing before the link configures the port itself
  if (::tcsetattr(slave_, TCSANOW, &t) != 0)
    throw std::runtime_error("fake board: cannot make " + slave_path_ + " raw");
  stream_.assign(master_);
  script_ = [this](const Seen& req) { answer(req); };
  read_more();
}

FakeBoard::~FakeBoard() {
  boost::system::error_code ec;
  stream_.close(ec);  // closes master_
  if (slave_ >= 0) ::close(slave_);
}

void FakeBoard::read_more() {
  stream_.async_read_some(asio::buffer(buf_), [this](const boost::system::error_code& ec,
                                                     size_t n) {
    if (ec) return;  // closed by the destructor
    for (size_t i = 0; i < n; ++i) {
      if (decoder_.feed(buf_[i]) != proto::FeedResult::frame) continue;
      const proto::Frame& f = decoder_.frame();
      if (f.header.kind != proto::Kind::request) continue;
      Seen s;
      s.header = f.header;
      s.payload.assign(f.payload, f.payload + f.payload_size);
      s.crc = f.crc;
      s.at = Clock::now();
      requests_.push_back(s);
      script_(s);
    }
    read_more();
  });
}

std::vector<Seen> FakeBoard::requests_of(proto::MsgType type) const {
  std::vector<Seen> out;
  for (const Seen& s : requests_)
    if (s.header.type == type) out.push_back(s);
  return out;
}

void FakeBoard::send(const proto::EncodedFrame& f) {
  asio::write(stream_, asio::buffer(f.bytes, f.size));
}

void FakeBoard::send_bytes(const std::vector<uint8_t>& bytes) {
  asio::write(stream_, asio::buffer(bytes));
}

void FakeBoard::answer(const Seen& req) {
  proto::EncodedFrame out;
  proto::Status st = proto::Status::ok;
  if (req.header.type == proto::msg_type::hello) {
    proto::Info info;
    info.boot_id = boot_id;
    std::strncpy(info.serial, serial.c_str(), proto::kSerialMax);
    std::strncpy(info.sensor_model, "fake", proto::kModelMax);
    st = proto::encode_reply(info, req.header, out);
  } else if (req.header.type == proto::msg_type::ping) {
    return ping_reply(req.header, ++pings_answered);
  } else {
    proto::Ack ack;
    ack.request_type = req.header.type;
    st = proto::encode_reply(ack, req.header, out);
  }
  if (st != proto::Status::ok) throw std::runtime_error("fake board: cannot encode a reply");
  send(out);
}

void FakeBoard::ping_reply(const proto::FrameHeader& to, uint64_t device_time_us) {
  proto::PingReply r;
  r.device_time_us = device_time_us;
  proto::EncodedFrame out;
  if (proto::encode_reply(r, to, out) != proto::Status::ok)
    throw std::runtime_error("fake board: cannot encode ping_reply");
  send(out);
}

void FakeBoard::nack(const Seen& req, proto::ErrorCode code) {
  proto::Nack n;
  n.request_type = req.header.type;
  n.code = code;
  proto::EncodedFrame out;
  if (proto::encode_reply(n, req.header, out) != proto::Status::ok)
    throw std::runtime_error("fake board: cannot encode nack");
  send(out);
}

}  // namespace link_test
