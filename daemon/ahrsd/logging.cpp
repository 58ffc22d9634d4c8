#include "logging.hpp"

#include <spdlog/sinks/rotating_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <stdexcept>

#include "ahrs/error.hpp"

namespace ahrs::ahrsd {
namespace {

std::string g_file;  // the one log of the process: set once in start_log
spdlog::level::level_enum g_level = spdlog::level::info;

void install(const std::string& file) {
  std::shared_ptr<spdlog::sinks::rotating_file_sink_mt> file_sink;
  try {
    file_sink = std::make_shared<spdlog::sinks::rotating_file_sink_mt>(file, 5u << 20, 3);
  } catch (const spdlog::spdlog_ex& e) {
    throw Error(Fault::io, "log " + file + ": " + e.what());
  }
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>(
      "ahrsd", spdlog::sinks_init_list{console, file_sink});
  logger->set_level(g_level);
  logger->flush_on(spdlog::level::info);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  spdlog::set_default_logger(logger);
}

}  // namespace

void start_log(const std::string& file, const std::string& level) {
  g_file = file;
  g_level = spdlog::level::from_str(level);
  install(file);
}

void reopen_log() {
  spdlog::default_logger()->flush();
  try {
    install(g_file);
    spdlog::info("log reopened (SIGHUP)");
  } catch (const std::exception& e) {
    spdlog::error("{}; logging goes on to the previous file", e.what());
  }
}

}  // namespace ahrs::ahrsd
