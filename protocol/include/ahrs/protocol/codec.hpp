// Field-by-field payload codec. Every message is a plain struct that lists its fields once, in
// wire order, in a static template:
//
//   template <class V, class M> static constexpr void fields(V& v, M& m) {
//     v(m.rate_hz, "rate_hz");            // scalar: integer, float, bool or one-byte enum
//     v(m.mag, "mag");                    // fixed array: N values back to back
//     v(m.serial, "serial");              // char[N]: string, u8 length + up to N-1 bytes
//     v(m.count, "count");                // a list's count is an ordinary earlier field...
//     v.list(m.samples, m.count, "samples");  // ...then `count` elements
//     v(m.settings, "settings");          // nested record (a struct with kName and fields())
//   }
//
// The same list drives the encoder (Writer), the decoder (Reader), the size bound checked at
// compile time (max_payload_size) and any other visitor (the tests print and parse fields by
// name with it). Bytes are written one by one, little-endian, never by memcpy of a struct, so
// the layout is the same on every compiler and alignment never matters. Floats are IEEE-754
// binary32 bit patterns; NaN and infinity are refused in both directions.
#pragma once
#include <bit>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "ahrs/protocol/status.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::protocol {

namespace detail {
template <class T>
concept Record = requires { T::kName; };
template <class T>
concept Scalar = std::is_arithmetic_v<T> || std::is_enum_v<T>;

template <class T>
constexpr size_t scalar_size() {
  static_assert(!std::is_floating_point_v<T> || std::is_same_v<T, float>, "floats are f32");
  static_assert(!std::is_enum_v<T> || sizeof(T) == 1, "enums are one byte on the wire");
  return std::is_same_v<T, bool> ? 1 : sizeof(T);
}

// Not NaN, not ±infinity: the same test as ahrs::core::finite (the protocol depends on libc only).
constexpr bool finite(float v) { return v == v && v <= 3.40282347e38f && v >= -3.40282347e38f; }

constexpr size_t bounded_strlen(const char* s, size_t cap) {
  size_t n = 0;
  while (n < cap && s[n] != '\0') ++n;
  return n;
}
}  // namespace detail

inline constexpr uint16_t kNoOffset = 0xffff;

// Where decoding stopped: the status, the byte offset in the payload of the value that failed
// (kNoOffset when none, e.g. trailing bytes) and that field's name (static string).
struct DecodeError {
  Status status = Status::ok;
  uint16_t offset = kNoOffset;
  const char* field = "";
};

class Writer {
 public:
  Writer(uint8_t* buf, size_t cap) : buf_(buf), cap_(cap) {}

  template <detail::Scalar T>
  void operator()(const T& v, const char* name) {
    if (status_ != Status::ok) return;
    if constexpr (std::is_same_v<T, bool>) {
      put(v ? 1u : 0u, 1, name);
    } else if constexpr (std::is_enum_v<T>) {
      if (!is_valid(v)) return fail(Status::bad_value, name);
      put(static_cast<uint8_t>(v), 1, name);
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!detail::finite(v)) return fail(Status::not_finite, name);
      put(std::bit_cast<uint32_t>(v), 4, name);
    } else {
      put(static_cast<uint64_t>(static_cast<std::make_unsigned_t<T>>(v)),
          detail::scalar_size<T>(), name);
    }
  }

  template <detail::Record T>
  void operator()(const T& r, const char*) {
    T::fields(*this, r);
  }

  template <class T, size_t N>
  void operator()(const T (&a)[N], const char* name) {
    if constexpr (std::is_same_v<T, char>) {
      const size_t len = detail::bounded_strlen(a, N);
      if (status_ != Status::ok) return;
      if (len >= N) return fail(Status::bad_string, name);  // no NUL: longer than N - 1
      put(static_cast<uint8_t>(len), 1, name);
      for (size_t i = 0; i < len; ++i) put(static_cast<uint8_t>(a[i]), 1, name);
    } else {
      for (size_t i = 0; i < N; ++i) (*this)(a[i], name);
    }
  }

  template <class T, size_t N, class C>
  void list(const T (&a)[N], const C& count, const char* name) {
    if (status_ != Status::ok) return;
    if (static_cast<size_t>(count) > N) return fail(Status::bad_count, name);
    for (size_t i = 0; i < static_cast<size_t>(count); ++i) (*this)(a[i], name);
  }

  Status status() const { return status_; }
  size_t size() const { return pos_; }
  const char* failed_field() const { return failed_field_; }

 private:
  void put(uint64_t v, size_t bytes, const char* name) {
    if (status_ != Status::ok) return;
    if (cap_ - pos_ < bytes) return fail(Status::payload_too_large, name);
    for (size_t i = 0; i < bytes; ++i) buf_[pos_++] = static_cast<uint8_t>(v >> (8 * i));
  }
  void fail(Status s, const char* name) {
    if (status_ != Status::ok) return;
    status_ = s;
    failed_field_ = name;
  }

  uint8_t* buf_;
  size_t cap_;
  size_t pos_ = 0;
  Status status_ = Status::ok;
  const char* failed_field_ = "";
};

class Reader {
 public:
  Reader(const uint8_t* buf, size_t n) : buf_(buf), n_(n) {}

  template <detail::Scalar T>
  void operator()(T& v, const char* name) {
    if (error_.status != Status::ok) return;
    const size_t at = pos_;
    uint64_t raw = 0;
    if (!get(raw, detail::scalar_size<T>(), name)) return;
    if constexpr (std::is_same_v<T, bool>) {
      if (raw > 1) return fail(Status::bad_value, at, name);
      v = raw != 0;
    } else if constexpr (std::is_enum_v<T>) {
      const T e = static_cast<T>(static_cast<uint8_t>(raw));
      if (!is_valid(e)) return fail(Status::bad_value, at, name);
      v = e;
    } else if constexpr (std::is_floating_point_v<T>) {
      const float f = std::bit_cast<float>(static_cast<uint32_t>(raw));
      if (!detail::finite(f)) return fail(Status::not_finite, at, name);
      v = f;
    } else {
      v = static_cast<T>(static_cast<std::make_unsigned_t<T>>(raw));
    }
  }

  template <detail::Record T>
  void operator()(T& r, const char*) {
    T::fields(*this, r);
  }

  template <class T, size_t N>
  void operator()(T (&a)[N], const char* name) {
    if constexpr (std::is_same_v<T, char>) {
      if (error_.status != Status::ok) return;
      const size_t at = pos_;
      uint64_t len = 0;
      if (!get(len, 1, name)) return;
      if (len >= N) return fail(Status::bad_string, at, name);
      for (size_t i = 0; i < len; ++i) {
        uint64_t c = 0;
        if (!get(c, 1, name)) return;
        if (c == 0) return fail(Status::bad_string, at, name);
        a[i] = static_cast<char>(c);
      }
      for (size_t i = len; i < N; ++i) a[i] = '\0';
    } else {
      for (size_t i = 0; i < N; ++i) (*this)(a[i], name);
    }
  }

  template <class T, size_t N, class C>
  void list(T (&a)[N], const C& count, const char* name) {
    if (error_.status != Status::ok) return;
    // The count was decoded just before; report the failure at the list's first byte.
    if (static_cast<size_t>(count) > N) return fail(Status::bad_count, pos_, name);
    for (size_t i = 0; i < static_cast<size_t>(count); ++i) (*this)(a[i], name);
  }

  // After the fields: trailing_bytes when the payload is longer than they are.
  Status finish() {
    if (error_.status == Status::ok && pos_ != n_) fail(Status::trailing_bytes, kNoOffset, "");
    return error_.status;
  }
  Status status() const { return error_.status; }
  const DecodeError& error() const { return error_; }
  size_t position() const { return pos_; }

 private:
  bool get(uint64_t& v, size_t bytes, const char* name) {
    if (n_ - pos_ < bytes) {
      fail(Status::truncated, pos_, name);
      return false;
    }
    v = 0;
    for (size_t i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(buf_[pos_++]) << (8 * i);
    return true;
  }
  void fail(Status s, size_t at, const char* name) {
    if (error_.status != Status::ok) return;
    error_.status = s;
    error_.offset = at > 0xfffe ? kNoOffset : static_cast<uint16_t>(at);
    error_.field = name;
  }

  const uint8_t* buf_;
  size_t n_;
  size_t pos_ = 0;
  DecodeError error_{};
};

// Upper bound of a message's payload (strings at their limit, lists full), at compile time.
class MaxSizer {
 public:
  template <detail::Scalar T>
  constexpr void operator()(const T&, const char*) {
    n += detail::scalar_size<T>();
  }
  template <detail::Record T>
  constexpr void operator()(const T& r, const char*) {
    T::fields(*this, r);
  }
  template <class T, size_t N>
  constexpr void operator()(const T (&a)[N], const char* name) {
    if constexpr (std::is_same_v<T, char>) {
      n += N;  // length byte + N - 1 characters
    } else {
      for (size_t i = 0; i < N; ++i) (*this)(a[i], name);
    }
  }
  template <class T, size_t N, class C>
  constexpr void list(const T (&a)[N], const C&, const char* name) {
    for (size_t i = 0; i < N; ++i) (*this)(a[i], name);
  }
  size_t n = 0;
};

template <class M>
constexpr size_t max_payload_size() {
  MaxSizer s;
  const M m{};
  M::fields(s, m);
  return s.n;
}

// Byte offset in the encoded payload of `m` of the member at `field` (e.g. &m.rate_hz), or
// kNoOffset when it is not one of m's fields: what a board puts in nack.offset for bad_value.
template <class M>
uint16_t payload_offset(const M& m, const void* field);

namespace detail {
class OffsetFinder {
 public:
  explicit OffsetFinder(const void* target) : target_(target) {}
  template <Scalar T>
  void operator()(const T& v, const char*) {
    mark(&v);
    pos_ += scalar_size<T>();
  }
  template <Record T>
  void operator()(const T& r, const char*) {
    mark(&r);
    T::fields(*this, r);
  }
  template <class T, size_t N>
  void operator()(const T (&a)[N], const char* name) {
    mark(&a);
    if constexpr (std::is_same_v<T, char>) {
      pos_ += 1 + bounded_strlen(a, N);
    } else {
      for (size_t i = 0; i < N; ++i) (*this)(a[i], name);
    }
  }
  template <class T, size_t N, class C>
  void list(const T (&a)[N], const C& count, const char* name) {
    mark(&a);
    const size_t n = static_cast<size_t>(count) < N ? static_cast<size_t>(count) : N;
    for (size_t i = 0; i < n; ++i) (*this)(a[i], name);
  }
  uint16_t found() const { return found_; }

 private:
  void mark(const void* p) {
    if (p == target_ && found_ == kNoOffset && pos_ < kNoOffset)
      found_ = static_cast<uint16_t>(pos_);
  }
  const void* target_;
  size_t pos_ = 0;
  uint16_t found_ = kNoOffset;
};
}  // namespace detail

template <class M>
uint16_t payload_offset(const M& m, const void* field) {
  detail::OffsetFinder f(field);
  M::fields(f, m);
  return f.found();
}

}  // namespace ahrs::protocol
