// The live reference compass of a swing: a serial port speaking NMEA 0183, read on its own
// coroutine while the swing runs. It keeps the magnetic headings it got with their arrival time.
// A sentence it cannot use for a heading (HDT without a declination) ends it with an error; a
// corrupt one (checksum, length) is counted and skipped, as the standard asks of a listener.
#pragma once
#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/serial_port.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "ahrs/swing/nmea.hpp"

namespace ahrs::swing {

class NmeaSource {
 public:
  using Clock = std::chrono::steady_clock;
  struct Reading {
    Clock::time_point at;
    double magnetic_deg;
  };
  // Headings kept: the newest this many (an hour of a 2 Hz compass).
  static constexpr std::size_t kMaxReadings = 10000;

  // A source that is fed by hand (tests) or by start().
  NmeaSource(boost::asio::any_io_executor ex, std::string path, std::optional<double> declination);

  // Opens `path` at 4800 baud (NMEA 0183's rate), drops what waited in the tty buffer (old
  // headings) and starts reading on ex. nullptr with `error` set ("nmea PATH: cannot open: ...").
  static std::shared_ptr<NmeaSource> start(boost::asio::any_io_executor ex, std::string path,
                                           std::optional<double> declination, std::string& error);

  // Closes the port: the reader ends. Idempotent.
  void stop();

  // Bytes as they arrived at `now`.
  void feed(const char* data, std::size_t n, Clock::time_point now);

  const std::string& path() const { return path_; }
  const std::deque<Reading>& readings() const { return readings_; }
  // Empty while the source is usable; else why not ("nmea PATH: HCHDT: ...").
  const std::string& error() const { return error_; }
  const std::string& sentence() const { return sentence_; }  // talker and type of the last good one
  uint64_t good() const { return good_; }
  uint64_t bad() const { return bad_; }
  bool ended() const { return ended_; }
  // " (N rejected: why)" after the count of rejected sentences, or "" when none was.
  std::string rejected_text() const;

 private:
  static void read(std::shared_ptr<NmeaSource> s);
  void line(const std::string& text, Clock::time_point now);

  boost::asio::serial_port port_;
  std::string path_;
  std::optional<double> declination_;
  NmeaLineReader lines_;
  std::deque<Reading> readings_;
  std::string error_, last_bad_, sentence_;
  uint64_t good_ = 0, bad_ = 0;
  bool ended_ = false;
  char buf_[256];
};

// Stops a source when the scope that started it ends, however it ends.
class NmeaStopper {
 public:
  explicit NmeaStopper(std::shared_ptr<NmeaSource> s) : s_(std::move(s)) {}
  NmeaStopper(const NmeaStopper&) = delete;
  NmeaStopper& operator=(const NmeaStopper&) = delete;
  ~NmeaStopper() {
    if (s_) s_->stop();
  }

 private:
  std::shared_ptr<NmeaSource> s_;
};

}  // namespace ahrs::swing
