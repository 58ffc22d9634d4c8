// The daemon's error codes (daemon/CONTROL.md, "Error codes"): the one table of them, with the
// fault each is. ahrsd throws and replies with them; ahrsctl's client turns a reply's code back
// into an ahrs::Error of that fault; tests hold CONTROL.md to this table.
#pragma once
#include <optional>
#include <string>
#include <string_view>

#include "ahrs/error.hpp"

namespace ahrs::control {

struct Code {
  std::string_view name;
  Fault fault;
};

inline constexpr Code kCodes[] = {
    {"bad_request", Fault::usage},     {"too_many_clients", Fault::refused},
    {"oversize", Fault::usage},        {"unknown_command", Fault::usage},
    {"bad_parameter", Fault::usage},   {"no_board", Fault::link},
    {"board_not_found", Fault::input}, {"ambiguous_board", Fault::usage},
    {"board_offline", Fault::link},    {"board_busy", Fault::refused},
    {"gate_refused", Fault::refused},  {"cancelled", Fault::interrupted},
    {"not_verified", Fault::refused},  {"board_rebooted", Fault::link},
    {"nack", Fault::refused},          {"no_dataset", Fault::failed},
    {"dataset_corrupt", Fault::link},  {"calibration_failed", Fault::failed},
    {"unsupported", Fault::refused},   {"failed", Fault::failed},
    {"shutting_down", Fault::link},    {"internal", Fault::internal},
};

// The fault of a daemon error code; nullopt for a code not in the table.
constexpr std::optional<Fault> fault_of(std::string_view code) {
  for (const Code& c : kCodes)
    if (c.name == code) return c.fault;
  return std::nullopt;
}

// The code a reply gives an error that has none of its own (one from a host library).
constexpr std::string_view code_of(Fault f) {
  switch (f) {
    case Fault::usage:
    case Fault::input: return "bad_parameter";
    case Fault::refused: return "gate_refused";
    case Fault::link: return "board_offline";
    case Fault::interrupted: return "cancelled";
    case Fault::internal: return "internal";
    case Fault::failed:
    case Fault::store:
    case Fault::io: return "failed";
  }
  return "internal";
}

// An error with a daemon code: its fault from the table (an unknown code is a bug: internal).
inline Error error(std::string_view code, const std::string& message) {
  const std::optional<Fault> f = fault_of(code);
  return Error(f.value_or(Fault::internal), message, std::string(f ? code : "internal"));
}

}  // namespace ahrs::control
