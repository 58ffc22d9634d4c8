#include "emu_client.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/random.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

namespace emu_test {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr size_t kMaxQueued = 100000;

}  // namespace

std::string emu_binary() { return std::string(AHRS_BINARY_DIR) + "/firmware/ports/emu/ahrs-emu"; }

proto::Frame Received::frame() const {
  proto::Frame f;
  f.header = header;
  f.payload = payload.data();
  f.payload_size = payload.size();
  return f;
}

// ---------------------------------------------------------------------------------------------

EmuProcess::EmuProcess(const std::vector<std::string>& args) {
  char tmpl[] = "/tmp/ahrs-emu-stderr-XXXXXX";
  const int err = mkstemp(tmpl);
  if (err < 0) throw ClientError("mkstemp failed");
  err_path_ = tmpl;
  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) throw ClientError("pipe failed");
  const std::string bin = emu_binary();
  std::vector<std::string> all{bin};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) throw ClientError("fork failed");
  if (pid_ == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the test
    dup2(out[1], STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  ::close(out[1]);
  ::close(err);
  out_ = out[0];
  // The first line on stdout is the pty path.
  const auto start = Clock::now();
  std::string line;
  while (line.empty() || line.back() != '\n') {
    pollfd p{out_, POLLIN, 0};
    if (since(start) > 20.0 || ::poll(&p, 1, 100) < 0) break;
    if (!(p.revents & (POLLIN | POLLHUP))) continue;
    char c;
    const ssize_t n = ::read(out_, &c, 1);
    if (n <= 0) break;
    line.push_back(c);
  }
  if (line.empty() || line.back() != '\n')
    throw ClientError("ahrs-emu printed no pty path; stderr: " + stderr_text());
  line.pop_back();
  pty_ = line;
}

EmuProcess::~EmuProcess() {
  if (pid_ > 0 && !exited_) {
    ::kill(pid_, SIGKILL);
    int st;
    ::waitpid(pid_, &st, 0);
  }
  if (out_ >= 0) ::close(out_);
  if (!err_path_.empty()) ::unlink(err_path_.c_str());
}

int EmuProcess::reap(int status) {
  exited_ = true;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

int EmuProcess::wait(double timeout_s) {
  const auto start = Clock::now();
  for (;;) {
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) return reap(st);
    if (since(start) > timeout_s) throw ClientError("ahrs-emu did not exit in time");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int EmuProcess::stop(int sig, double timeout_s) {
  if (exited_) throw ClientError("ahrs-emu already exited");
  ::kill(pid_, sig);
  try {
    return wait(timeout_s);
  } catch (const ClientError&) {
    ::kill(pid_, SIGKILL);
    int st;
    ::waitpid(pid_, &st, 0);
    exited_ = true;
    throw;
  }
}

std::string EmuProcess::stderr_text() const {
  std::ifstream in(err_path_);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---------------------------------------------------------------------------------------------

Client::Client(const std::string& path) : path_(path) { open_port(); }

Client::~Client() {
  if (fd_ >= 0) ::close(fd_);
}

void Client::open_port() {
  fd_ = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw ClientError("cannot open " + path_ + ": " + std::strerror(errno));
  termios t{};
  if (tcgetattr(fd_, &t) == 0) {
    cfmakeraw(&t);
    tcsetattr(fd_, TCSANOW, &t);
  }
  hung_up_ = false;
  decoder_.reset();
}

void Client::reopen() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  open_port();
}

void Client::send(const uint8_t* p, size_t n) {
  const auto start = Clock::now();
  while (n > 0 && !hung_up_) {
    const ssize_t w = ::write(fd_, p, n);
    if (w > 0) {
      p += w;
      n -= static_cast<size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) {
      hung_up_ = true;
      return;
    }
    if (since(start) > 2.0) return;  // the board does not read: the retry deals with it
    pollfd pf{fd_, POLLOUT, 0};
    ::poll(&pf, 1, 10);
  }
}

void Client::pump(double timeout_s) {
  if (hung_up_ || fd_ < 0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(timeout_s));
    return;
  }
  pollfd pf{fd_, POLLIN, 0};
  const int r = ::poll(&pf, 1, static_cast<int>(timeout_s * 1000.0 + 0.5));
  if (r <= 0) return;
  if ((pf.revents & (POLLHUP | POLLERR)) && !(pf.revents & POLLIN)) {
    hung_up_ = true;
    return;
  }
  uint8_t buf[1024];
  for (;;) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n < 0 && errno == EAGAIN) return;
    if (n <= 0) {
      hung_up_ = true;
      return;
    }
    for (ssize_t i = 0; i < n; ++i) {
      if (decoder_.feed(buf[i]) != proto::FeedResult::frame) continue;
      const proto::Frame& f = decoder_.frame();
      Received rec{f.header, std::vector<uint8_t>(f.payload, f.payload + f.payload_size)};
      if (f.header.kind == proto::Kind::event) {
        if (have_event_seq_ && f.header.seq != event_seq_ + 1) ++stats_.event_gaps;
        have_event_seq_ = true;
        event_seq_ = f.header.seq;
        if (events_.size() < kMaxQueued) events_.push_back(std::move(rec));
      } else if (f.header.kind == proto::Kind::reply) {
        replies_.push_back(std::move(rec));
      }
    }
  }
}

bool Client::exchange(const proto::EncodedFrame& req, proto::MsgType type, uint32_t seq,
                      Received& reply) {
  ++stats_.requests;
  const uint8_t zero = 0x00;
  for (int attempt = 0; attempt <= retries; ++attempt) {
    if (attempt > 0) {
      ++stats_.retries;
      send(&zero, 1);
    }
    send(req.bytes, req.size);
    const auto sent = Clock::now();
    while (since(sent) < reply_timeout_s) {
      pump(0.01);
      while (!replies_.empty()) {
        Received r = std::move(replies_.front());
        replies_.pop_front();
        bool ours = r.header.session == session_ && r.header.seq == seq;
        if (ours && r.header.type != type) {
          // ack and nack name the request in request_type.
          proto::Ack a;
          proto::Nack n;
          const proto::Frame f = r.frame();
          ours = (proto::decode_message(f, a) == proto::Status::ok && a.request_type == type) ||
                 (proto::decode_message(f, n) == proto::Status::ok && n.request_type == type);
        }
        if (ours) {
          reply = std::move(r);
          return true;
        }
        ++stats_.stale;
      }
    }
  }
  return false;
}

bool Client::exchange_with_recovery(
    const std::function<proto::Status(uint32_t, uint32_t, proto::EncodedFrame&)>& encode,
    proto::MsgType type, Received& reply) {
  for (int round = 0; round < 2; ++round) {
    proto::EncodedFrame f;
    const uint32_t seq = ++seq_;
    if (encode(session_, seq, f) != proto::Status::ok) throw ClientError("request does not encode");
    if (exchange(f, type, seq, reply)) {
      proto::Nack n;
      const proto::Frame fr = reply.frame();
      const bool bad_session = proto::decode_message(fr, n) == proto::Status::ok &&
                               n.code == proto::ErrorCode::bad_session;
      if (!bad_session) return true;
    }
    if (round == 1 || !recover_offline) break;
    // Offline (or the board lost our session): hello with a new session id every 1 s until
    // the board answers, then the request again as a new request.
    ++stats_.offline;
    bool back = false;
    for (int i = 0; i < 10 && !back; ++i) {
      const auto start = Clock::now();
      try {
        hello();
        back = true;
      } catch (const ClientError&) {
        const double left = 1.0 - since(start);
        if (left > 0) std::this_thread::sleep_for(std::chrono::duration<double>(left));
      }
    }
    if (!back) return false;
  }
  return false;
}

proto::Info Client::hello() {
  uint32_t id = 0;
  while (id == 0)
    if (getrandom(&id, sizeof id, 0) != static_cast<ssize_t>(sizeof id)) id = 0x5eed;
  session_ = id;
  proto::EncodedFrame f;
  const uint32_t seq = ++seq_;
  if (proto::encode_request(proto::Hello{}, session_, seq, f) != proto::Status::ok)
    throw ClientError("hello does not encode");
  Received r;
  if (!exchange(f, proto::msg_type::hello, seq, r)) throw ClientError("no reply to hello");
  proto::Info info;
  if (proto::decode_message(r.frame(), info) != proto::Status::ok)
    throw ClientError("reply to hello is not info");
  return info;
}

}  // namespace emu_test
