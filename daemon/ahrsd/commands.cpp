#include "commands.hpp"

#include <cmath>

#include "board.hpp"
#include "control.hpp"
#include "daemon.hpp"
#include "gates.hpp"

namespace ahrs::ahrsd {

const CommandTable& command_table() {
  static const CommandTable table = [] {
    CommandTable t;
    register_board_commands(t);
    register_stream_commands(t);
    register_calibrate_commands(t);
    register_verify_commands(t);
    register_swing_commands(t);
    return t;
  }();
  return table;
}

CommandContext::CommandContext(Daemon& d, std::weak_ptr<Connection> connection, ojson id,
                               nlohmann::json request)
    : daemon(d), connection_(std::move(connection)), id_(std::move(id)), request_(std::move(request)) {
  command_ = request_.value("cmd", "");
}

void CommandContext::event(const std::string& name, ojson fields) const {
  auto c = connection_.lock();
  if (!c || c->closed()) return;
  ojson e{{"id", id_}, {"event", name}};
  for (auto& [k, v] : fields.items()) e[k] = std::move(v);
  c->send(e);
}

void CommandContext::event_line(std::string line) const {
  auto c = connection_.lock();
  if (!c || c->closed()) return;
  c->send_line(std::move(line));
}

bool CommandContext::client_gone() const {
  auto c = connection_.lock();
  return !c || c->closed();
}

void CommandContext::allow(std::initializer_list<const char*> names) const {
  for (const auto& [key, value] : request_.items()) {
    if (key == "id" || key == "cmd" || key == "board") continue;
    bool known = false;
    for (const char* n : names) known = known || key == n;
    if (!known)
      throw control::error("bad_parameter", command_ + ": unknown parameter '" + key + "'");
  }
}

bool CommandContext::has(const char* name) const {
  auto it = request_.find(name);
  return it != request_.end() && !it->is_null();
}

uint64_t CommandContext::get_uint(const char* name, uint64_t fallback, uint64_t min,
                                  uint64_t max) const {
  if (!has(name)) return fallback;
  const auto& v = request_.at(name);
  if (!v.is_number_integer() || (v.is_number_integer() && !v.is_number_unsigned() && v.get<int64_t>() < 0))
    throw control::error("bad_parameter",
                         command_ + ": parameter " + name + ": expected a non-negative integer");
  const uint64_t x = v.get<uint64_t>();
  if (x < min || x > max)
    throw control::error("bad_parameter", command_ + ": parameter " + name + ": " +
                                              std::to_string(x) + " is outside [" +
                                              std::to_string(min) + ", " + std::to_string(max) +
                                              "]");
  return x;
}

double CommandContext::get_number(const char* name, double fallback, double min,
                                  double max) const {
  if (!has(name)) return fallback;
  const auto& v = request_.at(name);
  if (!v.is_number())
    throw control::error("bad_parameter", command_ + ": parameter " + name + ": expected a number");
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < min || x > max)
    throw control::error("bad_parameter", command_ + ": parameter " + name + ": " + v.dump() +
                                              " is outside [" + std::to_string(min) + ", " +
                                              std::to_string(max) + "]");
  return x;
}

bool CommandContext::get_bool(const char* name, bool fallback) const {
  if (!has(name)) return fallback;
  const auto& v = request_.at(name);
  if (!v.is_boolean())
    throw control::error("bad_parameter",
                         command_ + ": parameter " + name + ": expected true or false");
  return v.get<bool>();
}

std::string CommandContext::get_string(const char* name, const std::string& fallback,
                                       std::initializer_list<const char*> allowed) const {
  if (!has(name)) return fallback;
  const auto& v = request_.at(name);
  if (!v.is_string())
    throw control::error("bad_parameter", command_ + ": parameter " + name + ": expected a string");
  const std::string s = v.get<std::string>();
  if (allowed.size() == 0) return s;
  std::string list;
  for (const char* a : allowed) {
    if (s == a) return s;
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  throw control::error("bad_parameter",
                       command_ + ": parameter " + name + ": '" + s + "' is not one of " + list);
}

std::optional<std::string> CommandContext::board_id() const {
  auto it = request_.find("board");
  if (it == request_.end() || it->is_null()) return std::nullopt;
  if (!it->is_string())
    throw control::error("bad_parameter", command_ + ": parameter board: expected a string");
  return it->get<std::string>();
}

std::shared_ptr<Board> CommandContext::board() const { return daemon.select(board_id()); }

std::shared_ptr<Board> CommandContext::online_board(bool exclusive) const {
  auto b = board();
  if (!b->online()) {
    const std::string why = b->link().last_error();
    std::string state = "offline";
    if (b->state() == link::LinkState::closed) state = "offline: its port is not open";
    if (b->state() == link::LinkState::connecting) state = "offline: not answering yet";
    throw control::error("board_offline", "board " + b->id() + " is " + state +
                                              (why.empty() ? "" : " (" + why + ")"));
  }
  if (exclusive && b->busy())
    throw control::error("board_busy", "board " + b->id() + " is busy: " + b->busy_with());
  return b;
}

void require_reply(const Board& board, const std::string& what, const link::Response& r) {
  if (r.ok()) return;
  const std::string where = "board " + board.id() + ": " + what + ": ";
  switch (r.outcome) {
    case link::Outcome::nack: {
      std::string text = proto::is_quality_gate(r.nack.code)
                             ? "quality gate: " + gate_sentence(r.nack.code)
                             : gate_sentence(r.nack.code);
      if (r.nack.code == proto::ErrorCode::bad_value && r.nack.offset != proto::kNoOffset)
        text += " (field at byte " + std::to_string(r.nack.offset) + ")";
      throw control::error(proto::is_quality_gate(r.nack.code) ? "gate_refused" : "nack",
                           where + "the board refused: " + text);
    }
    case link::Outcome::offline:
    case link::Outcome::closed: throw control::error("board_offline", where + r.error);
    case link::Outcome::stopped: throw control::error("shutting_down", where + r.error);
    default: throw control::error("internal", where + r.error);
  }
}

}  // namespace ahrs::ahrsd
