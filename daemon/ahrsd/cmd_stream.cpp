// Streaming commands: stream (raw samples) and heading. Samples are forwarded to the client as
// events while they arrive; the reply at the end counts what was received and what was lost.
#include <cmath>

#include "board.hpp"
#include "commands.hpp"
#include "daemon.hpp"
#include "json_msg.hpp"

namespace ahrs::ahrsd {
namespace {

// Sequence bookkeeping of one stream: consecutive events differ by `divider` in sequence
// (PROTOCOL.md section 9); a larger step is lost samples.
struct GapCounter {
  uint32_t divider = 1;
  bool started = false;
  uint32_t first = 0, last = 0;
  uint64_t lost = 0, gaps = 0, out_of_order = 0;

  void add(uint32_t seq) {
    if (started) {
      const uint32_t step = seq - last;
      if (step == 0 || step >= 0x80000000u) {
        ++out_of_order;
        return;
      }
      if (step != divider) {
        ++gaps;
        lost += step / divider > 0 ? step / divider - 1 : 0;
      }
    } else {
      started = true;
      first = seq;
    }
    last = seq;
  }
};

struct LinkSnapshot {
  uint64_t lost_events, crc_errors, garbage, short_frames;
  explicit LinkSnapshot(const Board& b)
      : lost_events(b.link().stats().lost_events),
        crc_errors(b.link().stats().decoder.crc_errors),
        garbage(b.link().stats().decoder.garbage_bytes),
        short_frames(b.link().stats().decoder.short_frames) {}
  ojson since(const Board& b) const {
    const LinkSnapshot now(b);
    return ojson{{"lost_events", now.lost_events - lost_events},
                 {"crc_errors", now.crc_errors - crc_errors},
                 {"short_frames", now.short_frames - short_frames},
                 {"garbage_bytes", now.garbage - garbage}};
  }
};

[[noreturn]] void no_samples(const Board& b, const char* what, double timeout_s, bool closed) {
  if (closed)
    throw control::error(b.gone_code(), "board " + b.id() + ": stopped: " + b.gone_reason());
  throw control::error("board_offline", "board " + b.id() + ": no " + what + " for " +
                                            std::to_string(static_cast<int>(timeout_s)) +
                                            " s (board " + link::state_name(b.state()) + ")");
}

asio::awaitable<ojson> cmd_stream(CommandContext& ctx) {
  ctx.allow({"count", "divider", "timeout_s"});
  const uint64_t count = ctx.get_uint("count", 100, 1, 10000000);
  const auto divider = static_cast<uint16_t>(ctx.get_uint("divider", 1, 1, 65535));
  const double timeout_s = ctx.get_number("timeout_s", 5.0, 0.1, 3600.0);
  auto b = ctx.online_board();
  const proto::Info& info = b->info();
  const LinkSnapshot before(*b);
  const auto mb = co_await b->subscribe_raw(divider);
  ctx.event("stream_started", {{"board", b->id()},
                               {"mag_scale", info.mag_scale},
                               {"acc_scale", info.acc_scale},
                               {"gyro_scale", info.gyro_scale},
                               {"divider", divider}});
  const std::string id_json = ctx.id_json();
  GapCounter gaps;
  gaps.divider = divider;
  uint64_t received = 0;
  uint64_t t_first = 0, t_last = 0;
  const auto wait = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(timeout_s));
  while (received < count && !ctx.client_gone()) {
    auto s = co_await mb->pop(wait);
    if (!s) no_samples(*b, "samples", timeout_s, mb->closed());
    gaps.add(s->sequence);
    if (received == 0) t_first = s->device_time_us;
    t_last = s->device_time_us;
    ++received;
    ctx.event_line(raw_sample_event_line(id_json, *s));
  }
  ojson out{{"board", b->id()},
            {"received", received},
            {"requested", count},
            {"divider", divider},
            {"first_seq", gaps.first},
            {"last_seq", gaps.last},
            {"lost_samples", gaps.lost},
            {"gaps", gaps.gaps},
            {"out_of_order", gaps.out_of_order},
            {"dropped_by_daemon", mb->overflowed()},
            {"device_seconds", (t_last - t_first) * 1e-6},
            {"mag_scale", info.mag_scale},
            {"acc_scale", info.acc_scale},
            {"gyro_scale", info.gyro_scale}};
  out["link"] = before.since(*b);
  co_return out;
}

asio::awaitable<ojson> cmd_heading(CommandContext& ctx) {
  ctx.allow({"count", "divider", "reference", "declination"});
  const uint64_t count = ctx.get_uint("count", 10, 1, 10000000);
  Board::HeadingOptions opt;
  opt.divider = static_cast<uint16_t>(ctx.get_uint("divider", 10, 1, 65535));
  opt.reference = ctx.get_string("reference", "magnetic", {"magnetic", "true"}) == "true"
                      ? proto::HeadingReference::true_north
                      : proto::HeadingReference::magnetic;
  opt.declination_deg = static_cast<float>(ctx.get_number("declination", 0.0, -180.0, 180.0));
  auto b = ctx.online_board();
  const LinkSnapshot before(*b);
  const auto mb = co_await b->subscribe_heading(opt);
  GapCounter gaps;
  gaps.divider = opt.divider;
  uint64_t received = 0, calibrated = 0;
  double sum_sin = 0, sum_cos = 0, sum_pitch = 0, sum_roll = 0, max_rate = 0;
  constexpr double kRad = 3.14159265358979323846 / 180.0;
  const double timeout_s = 5.0 + opt.divider / 10.0;
  const auto wait = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(timeout_s));
  while (received < count && !ctx.client_gone()) {
    auto h = co_await mb->pop(wait);
    if (!h) no_samples(*b, "heading samples", timeout_s, mb->closed());
    gaps.add(h->sequence);
    ++received;
    if (h->calibrated) ++calibrated;
    sum_sin += std::sin(h->heading_deg * kRad);
    sum_cos += std::cos(h->heading_deg * kRad);
    sum_pitch += h->pitch_deg;
    sum_roll += h->roll_deg;
    max_rate = std::max(max_rate, static_cast<double>(h->gyro_rate_dps));
    ctx.event("heading", {{"t_us", h->device_time_us},
                          {"seq", h->sequence},
                          {"heading", h->heading_deg},
                          {"pitch", h->pitch_deg},
                          {"roll", h->roll_deg},
                          {"rate", h->gyro_rate_dps},
                          {"calibrated", h->calibrated},
                          {"reference", enum_name(h->reference)}});
  }
  ojson out{{"board", b->id()}, {"received", received}, {"requested", count}};
  if (received > 0) {
    const double n = static_cast<double>(received);
    double mean = std::atan2(sum_sin / n, sum_cos / n) / kRad;
    if (mean < 0) mean += 360.0;
    const double r = std::min(1.0, std::hypot(sum_sin / n, sum_cos / n));
    out["mean_heading"] = mean;
    out["heading_spread"] = r > 0 ? std::sqrt(-2.0 * std::log(r)) / kRad : 180.0;
    out["mean_pitch"] = sum_pitch / n;
    out["mean_roll"] = sum_roll / n;
    out["max_rate"] = max_rate;
  }
  out["calibrated"] = received > 0 && calibrated == received;
  out["reference"] = enum_name(opt.reference);
  out["lost_samples"] = gaps.lost;
  out["gaps"] = gaps.gaps;
  out["link"] = before.since(*b);
  co_return out;
}

}  // namespace

void register_stream_commands(CommandTable& t) {
  t["stream"] = cmd_stream;
  t["heading"] = cmd_heading;
}

}  // namespace ahrs::ahrsd
