#include "ahrs/link/blocking_client.hpp"

#include <cstdio>

namespace ahrs::link {

proto::Frame Event::frame() const { return frame_of(header, payload); }

BlockingClient::BlockingClient(LinkOptions options, size_t max_queued)
    : link_(io_, std::move(options), *this), max_queued_(max_queued > 0 ? max_queued : 1) {
  link_.start();
}

BlockingClient::~BlockingClient() {
  link_.stop();
  io_.restart();
  io_.poll();  // the stopped requests' completions, so none outlives the link
}

const proto::Info& BlockingClient::connect(double timeout_s) {
  const auto until = Clock::now() + seconds(timeout_s);
  while (!link_.online() && other_board_.empty()) {
    if (Clock::now() >= until || !run_one_until(until)) {
      char within[32];
      std::snprintf(within, sizeof within, " within %g s", timeout_s);
      throw Error(Fault::link, "no answer from " + link_.path() + within +
                                   (link_.last_error().empty() ? "" : ": " + link_.last_error()));
    }
  }
  if (!other_board_.empty()) throw Error(Fault::link, other_board_);
  return link_.info();
}

bool BlockingClient::next_event(Event& out, double timeout_s) {
  const auto until = Clock::now() + seconds(timeout_s);
  while (events_.empty()) {
    if (Clock::now() >= until || !run_one_until(until)) return false;
  }
  out = std::move(events_.front());
  events_.pop_front();
  return true;
}

void BlockingClient::pump(double timeout_s) {
  io_.restart();
  io_.run_for(seconds(timeout_s));
}

std::deque<Event> BlockingClient::take_events() {
  std::deque<Event> out;
  out.swap(events_);
  return out;
}

BlockingClient::Clock::duration BlockingClient::seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string BlockingClient::nack_text(const char* request, const proto::Nack& n) {
  return std::string(request) + ": nack " + proto::error_code_text(n.code) + " (offset " +
         std::to_string(n.offset) + ", detail " + std::to_string(n.detail) + ")";
}

bool BlockingClient::run_one_until(Clock::time_point until) {
  io_.restart();
  return io_.run_one_until(until) > 0;
}

void BlockingClient::on_link_state(LinkState, const std::string&) {}

void BlockingClient::on_session(const proto::Info&, bool) {}

void BlockingClient::on_event(const proto::Frame& f) {
  if (events_.size() >= max_queued_) {
    events_.pop_front();
    ++dropped_;
  }
  Event e;
  e.header = f.header;
  e.payload.assign(f.payload, f.payload + f.payload_size);
  events_.push_back(std::move(e));
}

void BlockingClient::on_other_board(const proto::Info&, const std::string& why) {
  other_board_ = why;
}

}  // namespace ahrs::link
