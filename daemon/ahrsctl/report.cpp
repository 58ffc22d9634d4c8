#include <cstdio>
#include <iostream>

#include "commands.hpp"

namespace ahrs::ahrsctl {

int print_failure(int exit_code, std::string message, const std::string& code, const Globals& g,
                  const ojson& concerns) {
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  if (g.json) {
    ojson e{{"code", code},
            {"message", message},
            {"exit_code", exit_code},
            {"command", g.command.empty() ? ojson(nullptr) : ojson(g.command)},
            {"board", g.board.empty() ? ojson(nullptr) : ojson(g.board)}};
    for (auto& [k, v] : concerns.items()) e[k] = v;
    std::cout << ojson{{"error", e}}.dump(2) << std::endl;
  }
  std::cout.flush();
  std::fprintf(stderr, "ahrsctl: %s\n", message.c_str());
  return exit_code;
}

int report_failure(const Globals& g, const Error& e, const ojson& concerns) {
  const bool bug = e.fault() == Fault::internal && e.code().empty();
  return print_failure(exit_code_of(e), (bug ? "internal error: " : "") + std::string(e.what()),
                       code_of(e), g, concerns);
}

int report_failure_after_document(const Globals& g, const Error& e) {
  if (!g.json) return report_failure(g, e);
  std::fprintf(stderr, "ahrsctl: %s\n", e.what());
  return exit_code_of(e);
}

}  // namespace ahrs::ahrsctl
