// The control commands (daemon/CONTROL.md). Each is a coroutine taking its request's context
// and returning the reply's `result` object, or throwing ahrs::Error (with a code of
// ahrs/control_codes.hpp). They are registered by name in one table (commands.cpp); a new command
// is one new cmd_*.cpp and one line there.
#pragma once
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/awaitable.hpp>
#include <initializer_list>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "ahrs/control_codes.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/link/board_link.hpp"

namespace ahrs::ahrsd {

namespace asio = boost::asio;
using ojson = nlohmann::ordered_json;
class Daemon;
class Connection;
class Board;

class CommandContext {
 public:
  CommandContext(Daemon& daemon, std::weak_ptr<Connection> connection, ojson id,
                 nlohmann::json request);

  Daemon& daemon;
  const std::string& command() const { return command_; }

  // Sends an event for this request ({"id": ..., "event": name, ...fields}).
  void event(const std::string& name, ojson fields) const;
  // Sends an event already written as one JSON line (made with id_json()).
  void event_line(std::string line) const;
  // This request's id as JSON text, for events written without a JSON tree.
  std::string id_json() const { return id_.dump(-1, ' ', false, ojson::error_handler_t::replace); }
  // True once the client went away: long operations may stop early.
  bool client_gone() const;
  std::shared_ptr<Connection> connection() const { return connection_.lock(); }

  // Parameters. allow() refuses any other key (bad_parameter); the getters refuse a value of
  // the wrong type or out of range, naming the parameter.
  void allow(std::initializer_list<const char*> names) const;
  bool has(const char* name) const;
  uint64_t get_uint(const char* name, uint64_t fallback, uint64_t min, uint64_t max) const;
  double get_number(const char* name, double fallback, double min, double max) const;
  bool get_bool(const char* name, bool fallback) const;
  std::string get_string(const char* name, const std::string& fallback,
                         std::initializer_list<const char*> allowed = {}) const;
  std::optional<std::string> board_id() const;
  // The whole request, for parameters that are lists or objects (swing's reference table).
  const nlohmann::json& request() const { return request_; }

  // The board of the request (its "board" parameter, or the only one). Throws ahrs::Error.
  std::shared_ptr<Board> board() const;
  // The same, and it must be online (board_offline) and not busy (board_busy, when `exclusive`).
  std::shared_ptr<Board> online_board(bool exclusive = false) const;

 private:
  std::weak_ptr<Connection> connection_;
  ojson id_;
  nlohmann::json request_;
  std::string command_;
};

using CommandFn = asio::awaitable<ojson> (*)(CommandContext&);
using CommandTable = std::map<std::string, CommandFn>;

const CommandTable& command_table();

// Registration, one per file.
void register_board_commands(CommandTable& t);      // cmd_board.cpp
void register_stream_commands(CommandTable& t);     // cmd_stream.cpp
void register_calibrate_commands(CommandTable& t);  // cmd_calibrate.cpp
// calibrate with mode host (cmd_calibrate_host.cpp), for cmd_calibrate.cpp's calibrate.
asio::awaitable<ojson> calibrate_on_host(CommandContext& ctx);
// The GA settings of a calibrate request: the paper's preset with `generations`, then the
// options given (seed, generations, population, subset, elite, accel_weight), checked against
// `samples`; an ahrs::Error, code bad_parameter, names the one out of range (cmd_calibrate.cpp).
core::GaSettings ga_request(CommandContext& ctx, uint32_t samples,
                            uint32_t generations = core::preset_paper().generations);
void register_verify_commands(CommandTable& t);     // cmd_verify.cpp
void register_swing_commands(CommandTable& t);      // cmd_swing.cpp

// Throws ahrs::Error unless r is a reply: nack (code "nack", the board's reason in plain
// words), offline or closed ("board_offline"), stopped ("shutting_down"). `what` names the step
// ("cannot store the calibration").
void require_reply(const Board& board, const std::string& what, const link::Response& r);

}  // namespace ahrs::ahrsd
