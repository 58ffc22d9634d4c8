// The one exception type host tools show to their user: a complete one-line message that names
// what went wrong and where ("data.csv:12: field mz: 'abc' is not a number"). Tools print it
// prefixed by their name and exit non-zero; nothing else is printed.
#pragma once
#include <stdexcept>
#include <string>

namespace ahrs::hostcal {

class UserError : public std::runtime_error {
 public:
  explicit UserError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace ahrs::hostcal
