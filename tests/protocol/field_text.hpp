// Test-side visitors over a message's fields() (see codec.hpp): its layout as table rows
// (offset, field, type), its values as "path: text" pairs, and the reverse (text into a struct).
// PROTOCOL.md uses the same notation, which is how the tests check the document against the code.
// The visitors are noinline: inlined at each of the ~300 fields of the protocol they made the
// tests take minutes to compile under the sanitizers.
#pragma once
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "ahrs/protocol/protocol.hpp"

namespace ahrs::protocol::test {

using detail::Record;
using detail::Scalar;

template <class T>
std::string type_name() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_enum_v<T>) return "u8";
  else if constexpr (std::is_same_v<T, float>) return "f32";
  else if constexpr (std::is_signed_v<T>) return "i" + std::to_string(8 * sizeof(T));
  else return "u" + std::to_string(8 * sizeof(T));
}

template <class T>
std::string value_text(const T& v) {
  char b[64];
  if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
  else if constexpr (std::is_enum_v<T>) return std::to_string(static_cast<unsigned>(v));
  else if constexpr (std::is_same_v<T, float>) {
    // The shortest text that reads back as the same float (at most 9 significant digits).
    for (int digits = 6; digits <= 9; ++digits) {
      std::snprintf(b, sizeof b, "%.*g", digits, static_cast<double>(v));
      if (std::strtof(b, nullptr) == v) break;
    }
  }
  else if constexpr (std::is_signed_v<T>) std::snprintf(b, sizeof b, "%" PRId64, static_cast<int64_t>(v));
  else std::snprintf(b, sizeof b, "%" PRIu64, static_cast<uint64_t>(v));
  return b;
}

// Parses one value as written in PROTOCOL.md: decimal or 0x-hex integers, floats, true/false.
template <class T>
bool parse_value(const std::string& s, T& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  if constexpr (std::is_same_v<T, bool>) {
    if (s == "true" || s == "1") return out = true, true;
    if (s == "false" || s == "0") return out = false, true;
    return false;
  } else if constexpr (std::is_same_v<T, float>) {
    // errno is not checked: strtof sets ERANGE for subnormal values, which read back exactly.
    const float f = std::strtof(s.c_str(), &end);
    if (*end != '\0' || !detail::finite(f)) return false;
    out = f;
    return true;
  } else if constexpr (std::is_enum_v<T> || std::is_unsigned_v<T>) {
    if (s[0] == '-') return false;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 0);
    using U = std::conditional_t<std::is_enum_v<T>, uint8_t, T>;
    if (*end != '\0' || errno != 0 || v > static_cast<unsigned long long>(static_cast<U>(~U{})))
      return false;
    out = static_cast<T>(v);
    return true;
  } else {
    const long long v = std::strtoll(s.c_str(), &end, 0);
    if (*end != '\0' || errno != 0 || v < static_cast<long long>(-(1LL << (8 * sizeof(T) - 1))) ||
        v > static_cast<long long>((1LL << (8 * sizeof(T) - 1)) - 1))
      return false;
    out = static_cast<T>(v);
    return true;
  }
}

struct LayoutRow {
  std::string offset;  // decimal, or "var" after a variable-length field
  std::string field;
  std::string type;
  bool operator==(const LayoutRow&) const = default;
};

// Table rows of a message: scalars and scalar arrays one row each, records flattened with
// "name." and "name[i].", strings "str(N)", lists one row "elem[]".
class Layout {
 public:
  std::vector<LayoutRow> rows;

  template <Scalar T>
  [[gnu::noinline]] void operator()(const T&, const char* name) {
    add(name, type_name<T>());
    pos_ += detail::scalar_size<T>();
  }
  template <Record T>
  [[gnu::noinline]] void operator()(const T& r, const char* name) {
    const std::string saved = prefix_;
    prefix_ += std::string(name) + ".";
    T::fields(*this, r);
    prefix_ = saved;
  }
  template <class T, size_t N>
  [[gnu::noinline]] void operator()(const T (&a)[N], const char* name) {
    if constexpr (std::is_same_v<T, char>) {
      add(name, "str(" + std::to_string(N - 1) + ")");
      fixed_ = false;
    } else if constexpr (Record<T>) {
      for (size_t i = 0; i < N; ++i) {
        const std::string saved = prefix_;
        prefix_ += std::string(name) + "[" + std::to_string(i) + "].";
        T::fields(*this, a[i]);
        prefix_ = saved;
      }
    } else {
      add(name, type_name<T>() + "[" + std::to_string(N) + "]");
      pos_ += N * detail::scalar_size<T>();
    }
  }
  template <class T, size_t N, class C>
  [[gnu::noinline]] void list(const T (&)[N], const C&, const char* name) {
    if constexpr (Record<T>) add(name, std::string(T::kName) + "[]");
    else add(name, type_name<T>() + "[]");
    fixed_ = false;
  }

 private:
  void add(const char* name, const std::string& type) {
    rows.push_back({fixed_ ? std::to_string(pos_) : "var", prefix_ + name, type});
  }
  std::string prefix_;
  size_t pos_ = 0;
  bool fixed_ = true;
};

template <class M>
std::vector<LayoutRow> layout_of() {
  Layout l;
  const M m{};
  M::fields(l, m);
  return l.rows;
}

// "path: value" pairs of a message, in wire order. Arrays of scalars as space-separated
// values, strings in double quotes, list elements as name[i].
class Collect {
 public:
  std::vector<std::pair<std::string, std::string>> values;

  template <Scalar T>
  [[gnu::noinline]] void operator()(const T& v, const char* name) {
    values.emplace_back(prefix_ + name, value_text(v));
  }
  template <Record T>
  [[gnu::noinline]] void operator()(const T& r, const char* name) {
    nest(std::string(name) + ".", r);
  }
  template <class T, size_t N>
  [[gnu::noinline]] void operator()(const T (&a)[N], const char* name) {
    if constexpr (std::is_same_v<T, char>) {
      std::string quoted = "\"";
      quoted.append(a, detail::bounded_strlen(a, N));
      quoted += '"';
      values.emplace_back(prefix_ + name, quoted);
    } else if constexpr (Record<T>) {
      for (size_t i = 0; i < N; ++i) nest(std::string(name) + "[" + std::to_string(i) + "].", a[i]);
    } else {
      std::string s;
      for (size_t i = 0; i < N; ++i) {
        if (i) s += ' ';
        s += value_text(a[i]);
      }
      values.emplace_back(prefix_ + name, s);
    }
  }
  template <class T, size_t N, class C>
  [[gnu::noinline]] void list(const T (&a)[N], const C& count, const char* name) {
    for (size_t i = 0; i < static_cast<size_t>(count) && i < N; ++i) {
      const std::string item = std::string(name) + "[" + std::to_string(i) + "]";
      if constexpr (Record<T>) nest(item + ".", a[i]);
      else values.emplace_back(prefix_ + item, value_text(a[i]));
    }
  }

 private:
  template <class T>
  void nest(const std::string& p, const T& r) {
    const std::string saved = prefix_;
    prefix_ += p;
    T::fields(*this, r);
    prefix_ = saved;
  }
  std::string prefix_;
};

template <class M>
std::vector<std::pair<std::string, std::string>> values_of(const M& m) {
  Collect c;
  M::fields(c, m);
  return c.values;
}

// The reverse of Collect: fills a struct from "path -> text". error names the first field that
// is missing or does not parse.
class Assign {
 public:
  explicit Assign(const std::map<std::string, std::string>& in) : in_(in) {}
  std::string error;

  template <Scalar T>
  [[gnu::noinline]] void operator()(T& v, const char* name) {
    const std::string* s = find(name);
    if (s != nullptr && !parse_value(*s, v)) fail(name, *s);
  }
  template <Record T>
  [[gnu::noinline]] void operator()(T& r, const char* name) {
    nest(std::string(name) + ".", r);
  }
  template <class T, size_t N>
  [[gnu::noinline]] void operator()(T (&a)[N], const char* name) {
    const std::string* s = nullptr;
    if constexpr (std::is_same_v<T, char>) {
      if ((s = find(name)) == nullptr) return;
      if (s->size() < 2 || s->front() != '"' || s->back() != '"' || s->size() - 2 >= N)
        return fail(name, *s);
      for (size_t i = 0; i < N; ++i) a[i] = i < s->size() - 2 ? (*s)[i + 1] : '\0';
    } else if constexpr (Record<T>) {
      for (size_t i = 0; i < N; ++i) nest(std::string(name) + "[" + std::to_string(i) + "].", a[i]);
    } else {
      if ((s = find(name)) == nullptr) return;
      size_t i = 0, at = 0;
      while (at < s->size() && error.empty()) {
        const size_t sp = s->find(' ', at);
        const std::string tok = s->substr(at, sp == std::string::npos ? std::string::npos : sp - at);
        at = sp == std::string::npos ? s->size() : sp + 1;
        if (tok.empty()) continue;
        if (i >= N || !parse_value(tok, a[i])) return fail(name, *s);
        ++i;
      }
      if (i != N) fail(name, *s);
    }
  }
  template <class T, size_t N, class C>
  [[gnu::noinline]] void list(T (&a)[N], const C& count, const char* name) {
    if (static_cast<size_t>(count) > N) return fail(name, "count > capacity");
    for (size_t i = 0; i < static_cast<size_t>(count); ++i) {
      const std::string item = std::string(name) + "[" + std::to_string(i) + "]";
      if constexpr (Record<T>) {
        nest(item + ".", a[i]);
      } else {
        const std::string* s = find(item.c_str());
        if (s != nullptr && !parse_value(*s, a[i])) fail(item.c_str(), *s);
      }
    }
  }

 private:
  const std::string* find(const char* name) {
    if (!error.empty()) return nullptr;
    const auto it = in_.find(prefix_ + name);
    if (it == in_.end()) {
      error = "missing field " + prefix_ + name;
      return nullptr;
    }
    return &it->second;
  }
  void fail(const char* name, const std::string& text) {
    if (error.empty()) error = "bad value for " + prefix_ + name + ": " + text;
  }
  template <class T>
  void nest(const std::string& p, T& r) {
    const std::string saved = prefix_;
    prefix_ += p;
    T::fields(*this, r);
    prefix_ = saved;
  }
  const std::map<std::string, std::string>& in_;
  std::string prefix_;
};

// Kinds of a message as text, e.g. "reply, event".
inline std::string kinds_text(uint8_t kinds) {
  std::string s;
  const char* names[] = {"request", "reply", "event"};
  for (int i = 0; i < 3; ++i)
    if ((kinds & (1u << i)) != 0) s += (s.empty() ? "" : ", ") + std::string(names[i]);
  return s;
}

}  // namespace ahrs::protocol::test
