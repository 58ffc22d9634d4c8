// One-line messages of the port on its console (under QEMU: semihosting, so on run-qemu's
// stderr), e.g.
//   Line().text("stack high-water ").dec(1234).text(" bytes").emit();
// prints "ahrs-mps2: stack high-water 1234 bytes", the prefix being the port's
// (port_hooks.hpp). Lines longer than kLineMax are cut.
#pragma once
#include <cstdint>

namespace ahrs::port {

inline constexpr uint32_t kLineMax = 160;

class Line {
 public:
  Line();
  Line& text(const char* s);
  Line& dec(uint64_t v);
  Line& hex(uint32_t v);  // 0x followed by 8 digits
  void emit();

 private:
  void put(char c);

  char buf_[kLineMax + 2];
  uint32_t len_ = 0;
};

}  // namespace ahrs::port
