#include "ahrs/swing/nmea_source.hpp"

#include <termios.h>

#include <boost/asio/buffer.hpp>

namespace ahrs::swing {

NmeaSource::NmeaSource(boost::asio::any_io_executor ex, std::string path,
                       std::optional<double> declination)
    : port_(ex), path_(std::move(path)), declination_(declination) {}

std::shared_ptr<NmeaSource> NmeaSource::start(boost::asio::any_io_executor ex, std::string path,
                                              std::optional<double> declination,
                                              std::string& error) {
  auto s = std::make_shared<NmeaSource>(ex, std::move(path), declination);
  boost::system::error_code ec;
  s->port_.open(s->path_, ec);
  if (!ec) s->port_.set_option(boost::asio::serial_port::baud_rate(4800), ec);
  if (ec) {
    error = "nmea " + s->path_ + ": cannot open: " + ec.message();
    return nullptr;
  }
  ::tcflush(s->port_.native_handle(), TCIFLUSH);
  read(s);
  return s;
}

void NmeaSource::stop() {
  boost::system::error_code ignored;
  port_.close(ignored);
}

// One read at a time; the handler keeps the source alive until the port is closed.
void NmeaSource::read(std::shared_ptr<NmeaSource> s) {
  NmeaSource& self = *s;
  self.port_.async_read_some(
      boost::asio::buffer(self.buf_),
      [s = std::move(s)](const boost::system::error_code& ec, std::size_t n) mutable {
        if (ec) {
          if (ec != boost::asio::error::operation_aborted && s->error_.empty())
            s->error_ = "nmea " + s->path_ + ": read failed: " + ec.message();
          s->ended_ = true;
          return;
        }
        s->feed(s->buf_, n, Clock::now());
        if (!s->ended_) read(std::move(s));
      });
}

void NmeaSource::feed(const char* data, std::size_t n, Clock::time_point now) {
  for (std::size_t i = 0; i < n && !ended_; ++i) {
    const std::optional<std::string> text = lines_.feed(data[i]);
    if (text && !text->empty()) line(*text, now);
  }
}

void NmeaSource::line(const std::string& text, Clock::time_point now) {
  std::string why;
  const std::optional<NmeaHeading> h = parse_nmea(text, &why);
  if (!h) {
    ++bad_;
    last_bad_ = why;
    return;
  }
  const std::optional<double> mag = magnetic_heading(*h, declination_, &why);
  if (!mag) {
    error_ = "nmea " + path_ + ": " + h->talker + h->type + ": " + why;
    ended_ = true;
    return;
  }
  ++good_;
  sentence_ = h->talker + h->type;
  readings_.push_back(Reading{now, *mag});
  if (readings_.size() > kMaxReadings) readings_.pop_front();
}

std::string NmeaSource::rejected_text() const {
  if (bad_ == 0) return "";
  return " (" + std::to_string(bad_) + " rejected: " + last_bad_ + ")";
}

}  // namespace ahrs::swing
