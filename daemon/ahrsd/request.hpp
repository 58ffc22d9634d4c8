// One control request line parsed and checked (daemon/CONTROL.md): a JSON object with an id
// (integer or string) and a cmd (string). Separate from the connection so it can be tested and
// fuzzed on its own: whatever the bytes, it returns, with an error code and message when the
// line is not a request.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace ahrs::ahrsd {

struct ParsedRequest {
  bool blank = false;          // an empty or all-blank line: ignored, no reply
  bool ok = false;             // a request; else error_code and error_message say why
  nlohmann::ordered_json id;   // null when the line has no usable id
  std::string cmd;
  nlohmann::json request;      // the whole object (parameters included)
  std::string error_code, error_message;
};

ParsedRequest parse_request(std::string_view line);

}  // namespace ahrs::ahrsd
