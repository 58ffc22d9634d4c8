// Templates of emu_client.hpp.
#pragma once
#include <chrono>
#include <string>

namespace emu_test {

template <class Req, class Rep>
bool Client::call(const Req& req, Rep& reply, proto::Nack& nack) {
  for (int round = 0;; ++round) {
    const ahrs::link::Response r = link_.request(req);
    if (r.outcome == ahrs::link::Outcome::nack) {
      nack = r.nack;
      return false;
    }
    if (r.outcome == ahrs::link::Outcome::reply) {
      std::string why;
      if (!r.decode(reply, &why)) throw ClientError(std::string(Req::kName) + ": " + why);
      return true;
    }
    if (round > 0 || !recovered(Req::kName, r))
      throw ClientError(std::string(Req::kName) + ": " + r.error);
  }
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
    const double left =
        std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
    Received r;
    if (left <= 0.0 || !next_event(r, left)) return false;
    if (proto::frame_is<E>(r.header) && proto::decode_message(r.frame(), out) == proto::Status::ok)
      return true;
  }
}

}  // namespace emu_test
