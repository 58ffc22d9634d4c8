#include "request.hpp"

namespace ahrs::ahrsd {
namespace {

ParsedRequest error(ParsedRequest r, const char* code, std::string message) {
  r.ok = false;
  r.error_code = code;
  r.error_message = std::move(message);
  return r;
}

}  // namespace

ParsedRequest parse_request(std::string_view line) {
  ParsedRequest r;
  r.id = nullptr;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.find_first_not_of(" \t") == std::string_view::npos) {
    r.blank = true;
    return r;
  }
  try {
    r.request = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {
    // Syntax errors, and also numbers beyond a double's range (1e999), which nlohmann reports
    // as out_of_range, not as a parse error.
    return error(std::move(r), "bad_request", std::string("not valid JSON: ") + e.what());
  }
  if (!r.request.is_object()) return error(std::move(r), "bad_request", "a request is a JSON object");
  const auto it = r.request.find("id");
  if (it == r.request.end()) return error(std::move(r), "bad_request", "field id: missing");
  if (!(it->is_number_integer() || it->is_string()))
    return error(std::move(r), "bad_request", "field id: expected an integer or a string");
  r.id = nlohmann::ordered_json(*it);
  const auto cmd = r.request.find("cmd");
  if (cmd == r.request.end() || !cmd->is_string())
    return error(std::move(r), "bad_request", "field cmd: missing or not a string");
  r.cmd = cmd->get<std::string>();
  r.ok = true;
  return r;
}

}  // namespace ahrs::ahrsd
