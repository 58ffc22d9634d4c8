// stream (raw samples as CSV) and heading.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "ahrs/hostcal/atomic_file.hpp"
#include "commands.hpp"
#include "location.hpp"

namespace ahrs::ahrsctl {
namespace {

struct StreamOptions {
  uint64_t count = 100;
  std::string out;
  bool raw = false;
  uint32_t divider = 1;
  double timeout_s = 5.0;
};

// A file that appears whole at the end or not at all: written to a temporary beside it and
// renamed over it only when everything was written.
class AtomicOutput {
 public:
  explicit AtomicOutput(std::string path) : path_(std::move(path)) {
    tmp_ = hostcal::temporary_of(path_, static_cast<long>(::getpid()));
    file_.open(tmp_, std::ios::binary | std::ios::trunc);
    if (!file_) throw Error(Fault::io, path_ + ": cannot write");
  }
  ~AtomicOutput() {
    if (!committed_) {
      file_.close();
      std::remove(tmp_.c_str());
    }
  }
  std::ostream& stream() { return file_; }
  void commit() {
    file_.flush();
    file_.close();
    if (!file_ || std::rename(tmp_.c_str(), path_.c_str()) != 0)
      throw Error(Fault::io, path_ + ": cannot write");
    committed_ = true;
  }

 private:
  std::string path_, tmp_;
  std::ofstream file_;
  bool committed_ = false;
};

void csv_line(std::ostream& out, const ojson& s, const double scale[3], bool raw) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f,%lld", s.value("t_us", 0.0) * 1e-6,
                static_cast<long long>(s.value("seq", 0ll)));
  out << buf;
  const char* groups[3] = {"mag", "acc", "gyro"};
  for (int gi = 0; gi < 3; ++gi) {
    const ojson& v = s[groups[gi]];
    for (int k = 0; k < 3; ++k) {
      const long long counts = v[k].get<long long>();
      if (raw) {
        out << ',' << counts;
      } else {
        std::snprintf(buf, sizeof buf, ",%.9g", static_cast<double>(counts) * scale[gi]);
        out << buf;
      }
    }
  }
  out << '\n';
}

// The units and scales, in the preamble magcal fit reads (hostcal csv.hpp): with --raw the
// values are counts of the scale, else in the unit, with the count beside it.
std::string preamble(const double scale[3], bool raw) {
  const char* group[3] = {"mag", "acc", "gyro"};
  const char* unit[3] = {"uT", "g", "dps"};
  std::string out = raw ? "# ahrsbench stream: sensor counts; t_s device seconds\n"
                        : "# ahrsbench stream: uT, g, dps; t_s device seconds\n";
  char buf[96];
  for (int gi = 0; gi < 3; ++gi) {
    if (!(scale[gi] > 0.0))  // a board without that sensor
      std::snprintf(buf, sizeof buf, "# %s: none\n", group[gi]);
    else if (raw)
      std::snprintf(buf, sizeof buf, "# %s: counts of %.9g %s\n", group[gi], scale[gi], unit[gi]);
    else
      std::snprintf(buf, sizeof buf, "# %s: %s (counts of %.9g %s)\n", group[gi], unit[gi],
                    scale[gi], unit[gi]);
    out += buf;
  }
  return out;
}

int cmd_stream(const Globals& g, const StreamOptions& o) {
  Client c(g.socket);
  ojson p = board_params(g);
  p["count"] = o.count;
  p["divider"] = o.divider;
  p["timeout_s"] = o.timeout_s;
  std::unique_ptr<AtomicOutput> file;
  if (!o.out.empty()) file = std::make_unique<AtomicOutput>(o.out);
  // With --json and no --out the samples go into the JSON document.
  const bool csv_to_stdout = o.out.empty() && !g.json;
  std::ostream* csv = file ? &file->stream() : csv_to_stdout ? &std::cout : nullptr;
  ojson samples = ojson::array();
  double scale[3] = {1, 1, 1};
  const ojson r = c.call("stream", p, [&](const ojson& e) {
    const std::string ev = e.value("event", "");
    if (ev == "stream_started") {
      scale[0] = e.value("mag_scale", 1.0);
      scale[1] = e.value("acc_scale", 1.0);
      scale[2] = e.value("gyro_scale", 1.0);
      if (csv != nullptr) *csv << preamble(scale, o.raw) << "t_s,seq,mx,my,mz,ax,ay,az,gx,gy,gz\n";
    } else if (ev == "sample") {
      if (csv != nullptr) csv_line(*csv, e, scale, o.raw);
      else samples.push_back({{"t_us", e["t_us"]}, {"seq", e["seq"]}, {"mag", e["mag"]},
                              {"acc", e["acc"]}, {"gyro", e["gyro"]}});
    }
  });
  if (file) file->commit();
  const uint64_t lost = r.value("lost_samples", 0ull);
  const ojson& l = r["link"];
  if (g.json) {
    ojson out = r;
    out["units"] = o.raw ? "counts" : "uT, g, dps";
    if (!o.out.empty()) out["file"] = o.out;
    else out["samples"] = samples;
    print_json(out);
  } else {
    std::fprintf(stderr, "%llu samples from %s: %llu lost in %llu gaps; link: %llu lost events, "
                         "%llu CRC errors\n",
                 r.value("received", 0ull), r.value("board", "").c_str(),
                 static_cast<unsigned long long>(lost), r.value("gaps", 0ull),
                 l.value("lost_events", 0ull), l.value("crc_errors", 0ull));
  }
  if (r.value("received", 0ull) < o.count) {
    return report_failure_after_document(
        g, Error(Fault::failed, "stream: only " + std::to_string(r.value("received", 0ull)) +
                                    " of " + std::to_string(o.count) + " samples"));
  }
  return 0;
}

struct HeadingOptions {
  uint64_t count = 10;
  uint32_t divider = 10;
  bool true_north = false;
  double declination = 0;
  bool declination_given = false;
  LocationOptions place;  // --location: the declination from the World Magnetic Model
};

int cmd_heading(const Globals& g, const HeadingOptions& o) {
  // A declination means true north: refused without --true rather than silently ignored (a
  // heading labelled magnetic that the technician believes true would be off by it).
  if (o.declination_given && !o.true_north)
    throw Error(Fault::usage,
                "heading: --declination applies to the true heading: add --true "
                "(without it the heading is magnetic)");
  Client c(g.socket);
  ojson p = board_params(g);
  p["count"] = o.count;
  p["divider"] = o.divider;
  const std::optional<double> wmm_declination = location_declination(o.place);
  if (o.true_north || wmm_declination) {
    p["reference"] = "true";
    p["declination"] = wmm_declination ? *wmm_declination : o.declination;
  }
  ojson samples = ojson::array();
  if (!g.json) std::printf("%10s %8s %7s %8s %7s %s\n", "t_s", "heading", "pitch", "roll", "rate", "cal");
  const ojson r = c.call("heading", p, [&](const ojson& e) {
    if (e.value("event", "") != "heading") return;
    if (g.json) {
      ojson s = e;
      s.erase("id");
      s.erase("event");
      samples.push_back(s);
      return;
    }
    std::printf("%10.3f %8.2f %7.2f %8.2f %7.2f %s\n", e.value("t_us", 0.0) * 1e-6,
                e.value("heading", 0.0), e.value("pitch", 0.0), e.value("roll", 0.0),
                e.value("rate", 0.0), e.value("calibrated", false) ? "yes" : "no");
    std::fflush(stdout);
  });
  if (g.json) {
    ojson out = r;
    out["samples"] = samples;
    print_json(out);
  } else if (r.contains("mean_heading")) {
    std::fprintf(stderr, "%llu headings from %s: mean %.2f deg (%s), spread %.2f deg, %s\n",
                 r.value("received", 0ull), r.value("board", "").c_str(),
                 r.value("mean_heading", 0.0), r.value("reference", "").c_str(),
                 r.value("heading_spread", 0.0),
                 r.value("calibrated", false) ? "calibrated" : "NOT calibrated");
  }
  return 0;
}

}  // namespace

void add_stream_commands(CLI::App& app, Registry& r) {
  auto so = std::make_shared<StreamOptions>();
  CLI::App* s = app.add_subcommand(
      "stream", "raw samples as CSV t_s,seq,mx,my,mz,ax,ay,az,gx,gy,gz (device seconds, uT, g, "
                "dps; counts with --raw) after a '#' preamble naming units and scales, readable "
                "by magcal fit; gaps reported on stderr");
  s->add_option("--count", so->count, "samples to receive")->check(CLI::Range(1, 10000000))->capture_default_str();
  s->add_option("--out", so->out, "write the CSV to FILE (whole or not at all) instead of stdout");
  s->add_flag("--raw", so->raw, "sensor counts instead of units");
  s->add_option("--divider", so->divider, "one sample in this many")->check(CLI::Range(1, 65535))->capture_default_str();
  s->add_option("--timeout", so->timeout_s, "give up after this many seconds without a sample")
      ->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  r.push_back({s, [so](const Globals& g) { return cmd_stream(g, *so); }});

  auto ho = std::make_shared<HeadingOptions>();
  CLI::App* h = app.add_subcommand("heading", "the board's tilt-compensated heading");
  h->add_option("--count", ho->count, "headings to receive")->check(CLI::Range(1, 10000000))->capture_default_str();
  h->add_option("--divider", ho->divider, "one heading per this many sensor samples")
      ->check(CLI::Range(1, 65535))->capture_default_str();
  h->add_flag("--true", ho->true_north, "true heading (magnetic + --declination)");
  CLI::Option* decl = h->add_option("--declination", ho->declination, "degrees, east positive (with --true)")
      ->check(CLI::Range(-180.0, 180.0))
      ->each([ho](const std::string&) { ho->declination_given = true; });
  add_location_options(h, ho->place, false);
  h->get_option("--location")->excludes(decl);
  r.push_back({h, [ho](const Globals& g) { return cmd_heading(g, *ho); }});
}

}  // namespace ahrs::ahrsctl
