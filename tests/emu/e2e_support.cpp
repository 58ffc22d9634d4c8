#include "e2e_support.hpp"

#include "ahrs/app/run_settings.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <thread>

#include "ahrs/fastga/download.hpp"

namespace emu_test {

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

proto::CalStart cal_start(uint16_t samples, uint32_t generations, uint64_t seed) {
  proto::CalStart s;
  s.dataset_size = samples;
  s.generations = generations;
  s.seed = seed;
  return s;
}

proto::CalResult wait_result(Client& c, uint32_t dataset_id, double timeout_s) {
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    proto::CalResult r;
    if (c.wait_event(r, 0.5) && r.dataset_id == dataset_id) return r;
    proto::CalProgress p;
    proto::Nack n;
    EXPECT_TRUE(c.call(proto::CalStatus{}, p, n)) << "cal_status refused";
    if (p.phase == proto::CalPhase::done || p.phase == proto::CalPhase::failed ||
        p.phase == proto::CalPhase::cancelled) {
      // The result event may have been lost on a faulty link: ask for it.
      proto::CalResult got;
      if (c.call(proto::CalResultGet{}, got, n) && got.dataset_id == dataset_id) return got;
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
        timeout_s)
      throw ClientError("no cal_result in time");
  }
}

void download(Client& c, Download& d) {
  proto::Nack n;
  ASSERT_TRUE(c.call(proto::DatasetInfoGet{}, d.info, n)) << proto::error_code_text(n.code);
  ahrs::fastga::DatasetDownload dl;
  ASSERT_EQ(dl.begin(d.info), ahrs::fastga::DownloadError::none) << dl.text();
  while (!dl.complete()) {
    const proto::DatasetRead rq = dl.next();
    proto::DatasetChunk ch;
    ASSERT_TRUE(c.call(rq, ch, n)) << "dataset_read " << rq.offset << ": "
                                   << proto::error_code_text(n.code);
    ASSERT_EQ(dl.accept(rq, ch), ahrs::fastga::DownloadError::none) << dl.text();
  }
  ASSERT_EQ(dl.finish(), ahrs::fastga::DownloadError::none) << dl.text();
  d.crc = dl.crc();
  d.data = dl.data();
}

Replay replay(const Download& d) { return ahrs::fastga::replay_run(d.data, d.info.settings); }

double direction_error_rms(const nlohmann::json& truth, const proto::CalResult& r) {
  const auto& d = truth["distortion"];
  const double scale = d["scale"].get<double>();
  const double mag_scale = truth["sensor"]["mag"]["scale"].get<double>();
  core::Genes g;
  for (int i = 0; i < 9; ++i) g.s[i] = r.genes[i];
  double sum = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2.0 * i + 1) / n, rr = std::sqrt(1 - z * z), ph = i * 2.399963229728653;
    const double x[3] = {rr * std::cos(ph), rr * std::sin(ph), z};
    double counts[3];
    for (int a = 0; a < 3; ++a) {
      double v = x[a];
      for (int b = 0; b < 3; ++b) v += d["K"][a][b].get<double>() * x[b];
      counts[a] = (scale * v + d["bias"][a].get<double>()) / mag_scale;
    }
    const core::Vec3f nrm{float((counts[0] - r.centre[0]) / r.scale),
                          float((counts[1] - r.centre[1]) / r.scale),
                          float((counts[2] - r.centre[2]) / r.scale)};
    const core::Vec3f c = core::correct(g, nrm);
    const double len = std::sqrt(double(c.x) * c.x + double(c.y) * c.y + double(c.z) * c.z);
    const double cosang = (c.x * x[0] + c.y * x[1] + c.z * x[2]) / len;
    const double ang = std::acos(std::fmin(1.0, cosang)) * 180.0 / M_PI;
    sum += ang * ang;
  }
  return std::sqrt(sum / n);
}

std::vector<std::string> read_lines(const std::string& path, size_t n, double timeout_s) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK);
  std::vector<std::string> lines;
  if (fd < 0) return lines;
  termios t{};
  if (tcgetattr(fd, &t) == 0) {
    cfmakeraw(&t);
    tcsetattr(fd, TCSANOW, &t);
  }
  tcflush(fd, TCIFLUSH);  // old sentences buffered while nobody read
  std::string cur;
  bool synced = false;
  const auto start = std::chrono::steady_clock::now();
  while (lines.size() < n &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < timeout_s) {
    char c;
    if (::read(fd, &c, 1) != 1) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    if (c == '\r') continue;
    if (c != '\n') {
      cur.push_back(c);
      continue;
    }
    if (synced) lines.push_back(cur);
    synced = true;
    cur.clear();
  }
  ::close(fd);
  return lines;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace emu_test
