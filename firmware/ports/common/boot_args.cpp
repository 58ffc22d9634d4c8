#include "boot_args.hpp"

#include <string.h>

namespace ahrs::port {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// Appends s to the message, truncating at the capacity.
void append(char* out, uint32_t cap, const char* s, uint32_t n) {
  uint32_t len = static_cast<uint32_t>(strlen(out));
  for (uint32_t i = 0; i < n && s[i] != '\0' && len + 1 < cap; ++i) out[len++] = s[i];
  out[len] = '\0';
}

bool fail(char* error, uint32_t cap, const char* word, uint32_t word_len, const char* why) {
  if (cap == 0) return false;
  error[0] = '\0';
  append(error, cap, "boot argument '", 15);
  append(error, cap, word, word_len);
  append(error, cap, "': ", 3);
  append(error, cap, why, static_cast<uint32_t>(strlen(why)));
  return false;
}

bool parse_u64(const char* s, uint32_t n, uint64_t max, uint64_t& out) {
  if (n == 0 || n > 20) return false;
  uint64_t v = 0;
  for (uint32_t i = 0; i < n; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    const uint64_t d = static_cast<uint64_t>(s[i] - '0');
    if (v > (max - d) / 10) return false;
    v = v * 10 + d;
  }
  out = v;
  return true;
}

bool copy_text(const char* s, uint32_t n, char* out, uint32_t max) {
  if (n == 0 || n > max) return false;
  for (uint32_t i = 0; i < n; ++i) {
    if (s[i] < 0x21 || s[i] > 0x7e) return false;
    out[i] = s[i];
  }
  out[n] = '\0';
  return true;
}

}  // namespace

bool parse_boot_args(const char* line, BootArgs& out, char* error, uint32_t error_cap) {
  out = BootArgs{};
  if (error_cap > 0) error[0] = '\0';
  bool first = true;
  const char* p = line;
  for (;;) {
    while (is_space(*p)) ++p;
    if (*p == '\0') return true;
    const char* word = p;
    while (*p != '\0' && !is_space(*p)) ++p;
    const uint32_t len = static_cast<uint32_t>(p - word);
    if (first) {  // the program name
      first = false;
      continue;
    }
    const char* eq = static_cast<const char*>(memchr(word, '=', len));
    if (eq == nullptr) return fail(error, error_cap, word, len, "expected key=value");
    const uint32_t klen = static_cast<uint32_t>(eq - word);
    const char* value = eq + 1;
    const uint32_t vlen = len - klen - 1;
    auto key_is = [&](const char* k) { return strlen(k) == klen && memcmp(word, k, klen) == 0; };
    if (key_is("nv")) {
      if (!copy_text(value, vlen, out.nv, kBootPathMax))
        return fail(error, error_cap, word, len, "path empty, longer than 255 or not printable");
    } else if (key_is("seed")) {
      if (!parse_u64(value, vlen, UINT64_MAX, out.seed))
        return fail(error, error_cap, word, len, "not a decimal 64-bit number");
    } else if (key_is("preset")) {
      if (!copy_text(value, vlen, out.preset, kBootPresetMax))
        return fail(error, error_cap, word, len, "empty or longer than 11 characters");
    } else if (key_is("serial")) {
      if (!copy_text(value, vlen, out.serial, kBootSerialMax))
        return fail(error, error_cap, word, len, "1 to 24 printable ASCII characters");
    } else if (key_is("boot")) {
      uint64_t v = 0;
      if (!parse_u64(value, vlen, UINT32_MAX, v) || v == 0)
        return fail(error, error_cap, word, len, "not a non-zero decimal 32-bit number");
      out.boot_id = static_cast<uint32_t>(v);
    } else if (key_is("envelope")) {
      uint64_t v = 0;
      if (!parse_u64(value, vlen, 180, v) || v == 0)
        return fail(error, error_cap, word, len, "not whole degrees from 1 to 180");
      out.envelope_deg = static_cast<uint32_t>(v);
    } else {
      return fail(error, error_cap, word, len,
                  "unknown key (nv, seed, preset, serial, boot, envelope)");
    }
  }
}

}  // namespace ahrs::port
