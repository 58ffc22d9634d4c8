// The one exception type of the host side, as the firmware has its one core::Status: every host
// library and tool throws ahrs::Error, and each tool turns it into what its user sees through
// one table of its own (an exit code, the daemon's error reply), keyed by the fault and, where
// the fault has finer cases, by the code.
//
// The message is complete and one line: it names what went wrong and where ("data.csv:12:
// field mz: 'abc' is not a number"). A tool prints it prefixed by its name and nothing else.
#pragma once
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace ahrs {

// What kind of failure it is: what the user can do about it, and so how a tool reports it.
enum class Fault : uint8_t {
  usage,        // options, parameters or a request the command does not take
  input,        // a file, a value or a setting that cannot be used
  refused,      // the work ran and a check refused its result (code: the gate's name)
  failed,       // the work ran and did not succeed (a fit, a board's run, a verification)
  link,         // the board, its port or the daemon does not answer, or went away
  store,        // the results database cannot be reached or refused a write
  io,           // a file that cannot be written, a program that cannot be started
  interrupted,  // Ctrl-C or SIGTERM stopped it
  internal,     // a bug: nothing the user did or can fix
};

inline constexpr int kFaultCount = 9;

// The fault's name ("usage", "input", ...): for logs and JSON.
constexpr std::string_view fault_name(Fault f) {
  switch (f) {
    case Fault::usage: return "usage";
    case Fault::input: return "input";
    case Fault::refused: return "refused";
    case Fault::failed: return "failed";
    case Fault::link: return "link";
    case Fault::store: return "store";
    case Fault::io: return "io";
    case Fault::interrupted: return "interrupted";
    case Fault::internal: return "internal";
  }
  return "internal";
}

class Error : public std::runtime_error {
 public:
  // code: a finer case of the fault where the tool has one (an error code of the daemon's
  // CONTROL.md, a quality gate's name); empty otherwise.
  Error(Fault fault, const std::string& message, std::string code = {})
      : std::runtime_error(message), fault_(fault), code_(std::move(code)) {}
  [[nodiscard]] Fault fault() const noexcept { return fault_; }
  [[nodiscard]] const std::string& code() const noexcept { return code_; }

 private:
  Fault fault_;
  std::string code_;
};

// The base of a result that holds its failure instead of throwing it: a fit that fails is an
// outcome its callers tally (the benches count failed fits per method) or fall back from (lm
// from its ellipsoid start, magcal's auto model from the full one). The failure is the same
// type as a thrown one, with its fault: input when the samples or options cannot be used,
// failed when the work ran and gave nothing usable.
struct Failable {
  std::optional<Error> error;  // empty on success
  [[nodiscard]] bool ok() const { return !error; }
  // The failure's sentence; "" on success.
  [[nodiscard]] std::string why() const { return error ? error->what() : std::string(); }
};

}  // namespace ahrs
