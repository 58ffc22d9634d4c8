#include "console.hpp"

#include "port_hooks.hpp"

namespace ahrs::port {

Line::Line() { text(kConsolePrefix); }

void Line::put(char c) {
  if (len_ < kLineMax) buf_[len_++] = c;
}

Line& Line::text(const char* s) {
  while (*s != '\0') put(*s++);
  return *this;
}

Line& Line::dec(uint64_t v) {
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0);
  while (n > 0) put(digits[--n]);
  return *this;
}

Line& Line::hex(uint32_t v) {
  put('0');
  put('x');
  for (int shift = 28; shift >= 0; shift -= 4) put("0123456789abcdef"[(v >> shift) & 0xF]);
  return *this;
}

void Line::emit() {
  buf_[len_] = '\n';
  buf_[len_ + 1] = '\0';
  console_write(buf_);
  len_ = 0;
  text(kConsolePrefix);
}

}  // namespace ahrs::port
