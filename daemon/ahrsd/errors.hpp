// The one exception an operation of the daemon throws for its client: a code from CONTROL.md
// ("board_offline", "nack", ...) and a complete one-line message naming what and where.
#pragma once
#include <stdexcept>
#include <string>

namespace ahrs::ahrsd {

class CommandError : public std::runtime_error {
 public:
  CommandError(std::string code, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

}  // namespace ahrs::ahrsd
