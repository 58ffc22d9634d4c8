// ports, boards, info, ping, calibration, store, erase, cancel, turntable, runs.
#include <cstdio>
#include <iostream>

#include "ahrs/link/ports.hpp"
#include "cmd_export.hpp"
#include "commands.hpp"

namespace ahrs::ahrsctl {
namespace {

std::string text(const ojson& j, const char* key, const std::string& fallback = "-") {
  if (!j.contains(key) || j[key].is_null()) return fallback;
  return j[key].is_string() ? j[key].get<std::string>() : j[key].dump();
}

int cmd_ports(const Globals& g) {
  std::vector<link::PortInfo> ports;
  try {
    ports = link::list_ports();
  } catch (const Error& e) {
    throw Error(Fault::failed, e.what());
  }
  if (g.json) {
    ojson list = ojson::array();
    for (const auto& p : ports)
      list.push_back({{"name", p.name}, {"description", p.description}, {"transport", p.transport},
                      {"usb_vid", p.vid >= 0 ? ojson(p.vid) : ojson(nullptr)},
                      {"usb_pid", p.pid >= 0 ? ojson(p.pid) : ojson(nullptr)},
                      {"manufacturer", p.manufacturer}, {"product", p.product},
                      {"serial", p.serial}});
    print_json({{"ports", list}});
    return 0;
  }
  if (ports.empty()) {
    std::printf("no serial ports found\n");
    return 0;
  }
  std::printf("%-20s %-10s %-9s %-16s %s\n", "PORT", "TRANSPORT", "VID:PID", "SERIAL", "DESCRIPTION");
  for (const auto& p : ports) {
    char ids[16] = "-";
    if (p.vid >= 0) std::snprintf(ids, sizeof ids, "%04x:%04x", p.vid, p.pid);
    std::printf("%-20s %-10s %-9s %-16s %s\n", p.name.c_str(), p.transport.c_str(), ids,
                p.serial.empty() ? "-" : p.serial.c_str(), p.description.c_str());
  }
  return 0;
}

int cmd_boards(const Globals& g) {
  Client c(g.socket);
  const ojson r = c.call("boards", {});
  if (g.json) {
    print_json(r);
    return 0;
  }
  const ojson& boards = r["boards"];
  if (boards.empty()) {
    std::printf("no boards\n");
    return 0;
  }
  std::printf("%-14s %-28s %-10s %-8s %7s %7s %5s %s\n", "ID", "PORT", "STATE", "FIRMWARE",
              "RETRIES", "OFFLINE", "CRC", "BUSY");
  for (const auto& b : boards) {
    const ojson& l = b["link"];
    std::printf("%-14s %-28s %-10s %-8s %7s %7s %5s %s\n", text(b, "id").c_str(),
                text(b, "port").c_str(), text(b, "state").c_str(), text(b, "firmware").c_str(),
                text(l, "retries").c_str(), text(l, "went_offline").c_str(),
                text(l, "crc_errors").c_str(), text(b, "busy").c_str());
    if (b.contains("reason")) std::printf("  %s\n", text(b, "reason").c_str());
  }
  return 0;
}

std::string slots_text(const ojson& slots) {
  std::string s;
  for (size_t i = 0; i < slots.size(); ++i) {
    s += (i ? ", " : "") + std::to_string(i) + ": " + text(slots[i], "state");
    if (slots[i].value("state", "") != "empty") s += " #" + text(slots[i], "sequence");
  }
  return s;
}

void print_calibration(const ojson& c) {
  const std::string state = text(c, "state");
  std::printf("%-14s %s", "calibration", state.c_str());
  if (state == "stored") std::printf(" (slot %s)", text(c, "active_slot").c_str());
  std::printf("\n");
  if (state != "none") {
    const ojson& p = c["params"];
    std::printf("%-14s %s, method %s, dataset %s, fitness rms %s\n", "source",
                text(p, "source").c_str(), text(p, "method").c_str(), text(p, "dataset_id").c_str(),
                num(p.value("rms", 0.0)).c_str());
    std::string genes;
    for (const auto& v : p["genes"]) genes += num(v.get<double>()) + " ";
    std::printf("%-14s %s\n", "genes", genes.c_str());
    std::printf("%-14s [%s %s %s] counts, scale %s counts\n", "normalisation",
                num(p["centre"][0].get<double>()).c_str(), num(p["centre"][1].get<double>()).c_str(),
                num(p["centre"][2].get<double>()).c_str(), num(p.value("scale", 0.0)).c_str());
    if (c.contains("input_units")) {
      const ojson& u = c["input_units"];
      std::printf("%-14s [%s %s %s] uT\n", "bias", num(u["bias"][0].get<double>()).c_str(),
                  num(u["bias"][1].get<double>()).c_str(), num(u["bias"][2].get<double>()).c_str());
    }
  }
  std::printf("%-14s %s\n", "slots", slots_text(c["slots"]).c_str());
}

int cmd_info(const Globals& g) {
  Client c(g.socket);
  const ojson r = c.call("info", board_params(g));
  if (g.json) {
    print_json(r);
    return 0;
  }
  const ojson& i = r["info"];
  std::printf("%-14s %s\n", "board", text(r, "id").c_str());
  std::printf("%-14s %s\n", "port", text(r, "port").c_str());
  std::printf("%-14s %s\n", "state", text(r, "state").c_str());
  std::printf("%-14s %s (protocol %s)\n", "firmware", text(r, "firmware").c_str(),
              text(i, "protocol_version").c_str());
  std::printf("%-14s 0x%08llx\n", "boot id", i.value("boot_id", 0ull));
  std::printf("%-14s %s\n", "sensor", text(i, "sensor_model").c_str());
  std::printf("%-14s %s uT/count, +-%s uT\n", "magnetometer", num(i.value("mag_scale", 0.0)).c_str(),
              num(i.value("mag_full_scale", 0.0)).c_str());
  std::printf("%-14s %s g/count, +-%s g\n", "accelerometer", num(i.value("acc_scale", 0.0)).c_str(),
              num(i.value("acc_full_scale", 0.0)).c_str());
  std::printf("%-14s %s dps/count, +-%s dps\n", "gyro", num(i.value("gyro_scale", 0.0)).c_str(),
              num(i.value("gyro_full_scale", 0.0)).c_str());
  std::printf("%-14s %s Hz (max %s)\n", "sample rate", text(i, "sample_rate_hz").c_str(),
              text(i, "max_sample_rate_hz").c_str());
  std::printf("%-14s %s samples\n", "dataset", text(i, "dataset_capacity").c_str());
  const uint32_t caps = i.value("capabilities", 0u);
  std::string cs;
  const char* names[] = {"gyro", "temperature", "turntable", "accelerometer-term", "sample-acceptance"};
  for (int b = 0; b < 5; ++b)
    if (caps & (1u << b)) cs += (cs.empty() ? "" : ", ") + std::string(names[b]);
  std::printf("%-14s %s\n", "capabilities", cs.empty() ? "-" : cs.c_str());
  print_calibration(r["calibration"]);
  const ojson& l = r["link"];
  std::printf("%-14s %s requests, %s retries, %s CRC errors, %s lost events\n", "link",
              text(l, "requests").c_str(), text(l, "retries").c_str(),
              text(l, "crc_errors").c_str(), text(l, "lost_events").c_str());
  return 0;
}

int cmd_ping(const Globals& g) {
  Client c(g.socket);
  const ojson r = c.call("ping", board_params(g));
  if (g.json) {
    print_json(r);
    return 0;
  }
  std::printf("pong from %s: device time %.3f s, round trip %.1f ms\n", text(r, "board").c_str(),
              r.value("device_time_us", 0.0) * 1e-6, r.value("rtt_ms", 0.0));
  return 0;
}

int cmd_calibration(const Globals& g, const ExportOptions& e) {
  Client c(g.socket);
  const ojson r = c.call("calibration", board_params(g));
  if (write_export(e, r)) return 0;
  if (g.json) {
    print_json(r);
    return 0;
  }
  std::printf("%-14s %s\n", "board", text(r, "board").c_str());
  print_calibration(r);
  return 0;
}

struct SlotOptions {
  std::string slot;
  bool force = false;
  std::string reason;
};

int cmd_store(const Globals& g, const SlotOptions& o) {
  if (o.force && o.reason.find_first_not_of(" \t") == std::string::npos)
    throw Error(Fault::usage, "store: --force needs --reason TEXT (recorded with the run)");
  if (!o.force && !o.reason.empty()) throw Error(Fault::usage, "store: --reason goes with --force");
  Client c(g.socket);
  ojson p = board_params(g);
  if (!o.slot.empty()) p["slot"] = o.slot;
  if (o.force) {
    p["force"] = true;
    p["reason"] = o.reason;
  }
  const ojson r = c.call("store", p);
  if (g.json) {
    print_json(r);
    return 0;
  }
  std::printf("stored on %s: slot %s, sequence %s%s\n", text(r, "board").c_str(),
              text(r, "slot").c_str(), text(r, "sequence").c_str(),
              r.contains("run_id") ? (" (run " + text(r, "run_id") + ")").c_str() : "");
  if (r.value("forced", false))
    std::printf("  FORCED over: %s (reason recorded: %s)\n", text(r, "overridden").c_str(), o.reason.c_str());
  return 0;
}

int cmd_erase(const Globals& g, const SlotOptions& o) {
  Client c(g.socket);
  ojson p = board_params(g);
  if (!o.slot.empty()) p["slot"] = o.slot;
  const ojson r = c.call("erase", p);
  if (g.json) {
    print_json(r);
    return 0;
  }
  std::printf("erased on %s: slots %s (the active calibration stays applied until reset)\n",
              text(r, "board").c_str(), r["erased_slots"].dump().c_str());
  return 0;
}

int cmd_cancel(const Globals& g) {
  Client c(g.socket);
  const ojson r = c.call("cancel", board_params(g));
  if (g.json) print_json(r);
  else std::printf("cancelled the %s on %s\n", text(r, "cancelled", "calibration").c_str(), text(r, "board").c_str());
  return 0;
}

struct TurntableOptions {
  double heading = -1, pitch = 0, roll = 0;
  bool resume = false;
};

int cmd_turntable(const Globals& g, const TurntableOptions& o) {
  if (!o.resume && o.heading < 0)
    throw Error(Fault::usage, "turntable: give --heading DEG or --resume");
  Client c(g.socket);
  ojson p = board_params(g);
  if (o.resume) {
    p["resume"] = true;
  } else {
    p["heading"] = o.heading;
    p["pitch"] = o.pitch;
    p["roll"] = o.roll;
  }
  const ojson r = c.call("turntable", p);
  if (g.json) print_json(r);
  else if (o.resume) std::printf("%s: turntable back to the calibration manoeuvre\n", text(r, "board").c_str());
  else std::printf("%s: turntable holding heading %s, pitch %s, roll %s\n", text(r, "board").c_str(),
                   num(o.heading).c_str(), num(o.pitch).c_str(), num(o.roll).c_str());
  return 0;
}

int cmd_runs(const Globals& g, int limit) {
  Client c(g.socket);
  ojson p = board_params(g);
  p["limit"] = limit;
  const ojson r = c.call("runs", p);
  if (g.json) {
    print_json(r);
    return 0;
  }
  std::printf("%-26s %-12s %-9s %-6s %-20s %-10s %s\n", "RUN", "BOARD", "KIND", "METHOD",
              "STATUS", "VERIFIED", "STARTED");
  for (const auto& run : r["runs"])
    std::printf("%-26s %-12s %-9s %-6s %-20s %-10s %s\n", text(run, "run_id").c_str(),
                text(run, "serial").c_str(), text(run, "kind").c_str(), text(run, "method").c_str(),
                text(run, "status").c_str(), text(run, "verified").c_str(),
                text(run, "started_utc").c_str());
  std::printf("records in %s\n", text(r, "data_dir").c_str());
  return 0;
}

}  // namespace

void add_board_commands(CLI::App& app, Registry& r) {
  r.push_back({app.add_subcommand("ports", "serial ports of this machine (libserialport: USB "
                                           "vendor/product id, serial number; no daemon needed)"),
               cmd_ports});
  r.push_back({app.add_subcommand("boards", "the boards ahrsd owns, their state and link counters"),
               cmd_boards});
  r.push_back({app.add_subcommand("info", "what the board is: firmware, sensors, calibration"),
               cmd_info});
  r.push_back({app.add_subcommand("ping", "round trip to the board"), cmd_ping});
  CLI::App* cal = app.add_subcommand("calibration", "the active calibration and both NV slots");
  auto exporting = add_export_options(cal);
  r.push_back({cal, [exporting](const Globals& g) { return cmd_calibration(g, *exporting); }});
  auto store = std::make_shared<SlotOptions>();
  CLI::App* s = app.add_subcommand(
      "store", "write the active calibration to non-volatile memory: only a run verified IDENTICAL "
               "(on-device) or a host run that passed its gates (exit 8 otherwise)");
  s->add_option("--slot", store->slot, "0, 1 or auto (the slot not holding the newest copy)")
      ->check(CLI::IsMember({"0", "1", "auto"}));
  s->add_flag("--force", store->force, "store although the run is not verified (needs --reason)");
  s->add_option("--reason", store->reason, "why --force: recorded in the run's store.json");
  r.push_back({s, [store](const Globals& g) { return cmd_store(g, *store); }});
  auto erase = std::make_shared<SlotOptions>();
  CLI::App* e = app.add_subcommand("erase", "erase stored calibrations");
  e->add_option("--slot", erase->slot, "0, 1 or both (default both)")
      ->check(CLI::IsMember({"0", "1", "both"}));
  r.push_back({e, [erase](const Globals& g) { return cmd_erase(g, *erase); }});
  r.push_back({app.add_subcommand("cancel", "cancel the on-device calibration running"), cmd_cancel});
  auto tt = std::make_shared<TurntableOptions>();
  CLI::App* t = app.add_subcommand("turntable", "emulator only: hold the simulated board at an "
                                                "attitude, or resume the calibration manoeuvre");
  t->add_option("--heading", tt->heading, "heading in degrees [0, 360)")->check(CLI::Range(0.0, 359.999));
  t->add_option("--pitch", tt->pitch, "pitch in degrees")->check(CLI::Range(-90.0, 90.0));
  t->add_option("--roll", tt->roll, "roll in degrees")->check(CLI::Range(-180.0, 180.0));
  t->add_flag("--resume", tt->resume, "back to the calibration manoeuvre");
  r.push_back({t, [tt](const Globals& g) { return cmd_turntable(g, *tt); }});
  auto limit = std::make_shared<int>(20);
  CLI::App* runs = app.add_subcommand("runs", "recorded calibration runs (newest first)");
  runs->add_option("--limit", *limit, "how many")->check(CLI::Range(1, 100000));
  r.push_back({runs, [limit](const Globals& g) { return cmd_runs(g, *limit); }});
}

}  // namespace ahrs::ahrsctl
