// Templates of emu_client.hpp.
#pragma once
#include <chrono>
#include <functional>
#include <string>

namespace emu_test {

template <class Req, class Rep>
bool Client::call(const Req& req, Rep& reply, proto::Nack& nack) {
  Received r;
  const auto encode = [&](uint32_t session, uint32_t seq, proto::EncodedFrame& out) {
    return proto::encode_request(req, session, seq, out);
  };
  if (!exchange_with_recovery(encode, Req::kType, r))
    throw ClientError(std::string(Req::kName) + ": no reply, even after a new session");
  const proto::Frame f = r.frame();
  if (proto::frame_is<proto::Nack>(f.header)) {
    if (proto::decode_message(f, nack) != proto::Status::ok)
      throw ClientError(std::string(Req::kName) + ": undecodable nack");
    return false;
  }
  proto::DecodeError err;
  if (proto::decode_message(f, reply, &err) != proto::Status::ok)
    throw ClientError(std::string(Req::kName) + ": reply does not decode as " + Rep::kName +
                      " (field " + err.field + ")");
  return true;
}

template <class Req>
uint32_t Client::command(const Req& req) {
  proto::Ack ack;
  proto::Nack nack;
  if (!call(req, ack, nack))
    throw ClientError(std::string(Req::kName) + ": nack " + proto::error_code_text(nack.code));
  if (ack.request_type != Req::kType)
    throw ClientError(std::string(Req::kName) + ": ack for another request type");
  return ack.value;
}

template <class E>
bool Client::wait_event(E& out, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    while (!events_.empty()) {
      Received r = std::move(events_.front());
      events_.pop_front();
      const proto::Frame f = r.frame();
      if (proto::frame_is<E>(f.header) && proto::decode_message(f, out) == proto::Status::ok)
        return true;
    }
    const double left =
        std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
    if (left <= 0.0) return false;
    pump(left < 0.05 ? left : 0.05);
  }
}

inline bool Client::next_event(Received& out, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    if (!events_.empty()) {
      out = std::move(events_.front());
      events_.pop_front();
      return true;
    }
    const double left =
        std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
    if (left <= 0.0) return false;
    pump(left < 0.05 ? left : 0.05);
  }
}

}  // namespace emu_test
