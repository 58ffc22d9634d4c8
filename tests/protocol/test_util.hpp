// Small helpers shared by the protocol tests: a seeded PRNG (no std:: distributions, so every
// platform draws the same numbers), a visitor that fills any message with random valid values,
// and feeding bytes to a decoder.
#pragma once
#include <bit>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "ahrs/protocol/protocol.hpp"

namespace ahrs::protocol::test {

// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast and good enough to drive tests.
class Rng {
 public:
  explicit Rng(uint64_t seed) : s_(seed) {}
  uint64_t next() {
    uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  uint32_t below(uint32_t n) { return static_cast<uint32_t>(next() % n); }

 private:
  uint64_t s_;
};

// Fills every field with a random valid value (lists get a random count within capacity).
class Randomize {
 public:
  explicit Randomize(Rng& r) : r_(r) {}
  template <detail::Scalar T>
  void operator()(T& v, const char*) {
    if constexpr (std::is_same_v<T, bool>) {
      v = (r_.next() & 1) != 0;
    } else if constexpr (std::is_enum_v<T>) {
      do v = static_cast<T>(static_cast<uint8_t>(r_.next())); while (!is_valid(v));
    } else if constexpr (std::is_same_v<T, float>) {
      do v = std::bit_cast<float>(static_cast<uint32_t>(r_.next())); while (!detail::finite(v));
    } else {
      v = static_cast<T>(r_.next());
    }
  }
  template <detail::Record T>
  void operator()(T& rec, const char*) {
    T::fields(*this, rec);
  }
  template <class T, size_t N>
  void operator()(T (&a)[N], const char* name) {
    if constexpr (std::is_same_v<T, char>) {
      const size_t len = r_.below(N);  // 0 .. N - 1 characters
      for (size_t i = 0; i < N; ++i) a[i] = i < len ? static_cast<char>(' ' + r_.below(95)) : '\0';
    } else {
      for (size_t i = 0; i < N; ++i) (*this)(a[i], name);
    }
  }
  template <class T, size_t N, class C>
  void list(T (&a)[N], C& count, const char* name) {
    count = static_cast<C>(r_.below(N + 1));
    for (size_t i = 0; i < N; ++i) (*this)(a[i], name);
  }

 private:
  Rng& r_;
};

template <class M>
M random_message(Rng& r) {
  M m{};
  Randomize v(r);
  M::fields(v, m);
  return m;
}

// The kind a message is first allowed as (request, else reply, else event).
constexpr Kind kind_of_first(uint8_t kinds) {
  return (kinds & kAsRequest) ? Kind::request : (kinds & kAsReply) ? Kind::reply : Kind::event;
}

inline std::vector<uint8_t> bytes_of(const EncodedFrame& f) {
  return std::vector<uint8_t>(f.bytes, f.bytes + f.size);
}

// Feeds bytes; returns the frames delivered as their (header-and-payload) bytes re-encoded by
// the test, plus the number of error results.
struct FeedLog {
  std::vector<Frame> frames;               // header/crc only: payload pointers are stale
  std::vector<std::vector<uint8_t>> payloads;
  std::vector<Status> errors;
};

inline FeedLog feed_all(FrameDecoder& d, const std::vector<uint8_t>& bytes) {
  FeedLog log;
  for (uint8_t b : bytes) {
    const FeedResult r = d.feed(b);
    if (r == FeedResult::frame) {
      log.frames.push_back(d.frame());
      log.payloads.emplace_back(d.frame().payload, d.frame().payload + d.frame().payload_size);
    } else if (r == FeedResult::error) {
      log.errors.push_back(d.last_error());
    }
  }
  return log;
}

// Raw frame bytes (header + payload + CRC) of an encoded frame, by the library's own COBS
// decoder (used where a test needs to corrupt the inside of a frame and re-stuff it).
inline std::vector<uint8_t> raw_of(const EncodedFrame& f) {
  uint8_t raw[kMaxRawFrame];
  size_t n = 0;
  if (cobs_decode(f.bytes, f.size - 1, raw, sizeof raw, n) != Status::ok) return {};
  return std::vector<uint8_t>(raw, raw + n);
}

// COBS-stuffs any raw bytes (even an invalid frame) and appends the delimiter.
inline std::vector<uint8_t> stuff(const std::vector<uint8_t>& raw) {
  std::vector<uint8_t> out(cobs_max_encoded(raw.size()) + 1);
  size_t n = 0;
  if (cobs_encode(raw.data(), raw.size(), out.data(), out.size(), n) != Status::ok) return {};
  out.resize(n);
  out.push_back(0);
  return out;
}

}  // namespace ahrs::protocol::test
