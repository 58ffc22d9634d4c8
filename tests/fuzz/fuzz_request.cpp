// libFuzzer: the control socket's request parser (daemon/ahrsd/request.cpp). Whatever the
// line, it returns: a request with an id and a cmd, a blank line, or an error code and message.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "request.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const ahrs::ahrsd::ParsedRequest r = ahrs::ahrsd::parse_request(line);
  if (r.ok && (r.blank || !r.request.is_object() || !(r.id.is_string() || r.id.is_number_integer())))
    std::abort();
  if (!r.ok && !r.blank && (r.error_code.empty() || r.error_message.empty())) std::abort();
  // The reply the daemon would build from it must serialise (invalid UTF-8 is replaced).
  (void)nlohmann::ordered_json{{"id", r.id}, {"error", r.error_message}}.dump(
      -1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  return 0;
}
