// ahrs-onboard-bench: what the GA costs on the Cortex-M4F. Runs each preset on the firmware image
// under QEMU (scripts/run-qemu: -icount shift=3, sleep=off), reads the board's own device time
// of the GA phase from cal_result, and converts it:
//
//   instructions = elapsed_us × 125
//     -icount shift=3: QEMU advances its virtual clock by 2^3 ns per guest instruction, so the
//     25 MHz timer (40 ns per tick) moves one tick per 5 instructions and 1 µs of device time is
//     125 instructions; exact while the CPU executes (the App never sleeps during the GA), to
//     the 1 µs resolution of the report (±125 instructions). The count covers everything the
//     CPU did in that phase: the GA, and the App's sampling at its rate (100 Hz) and link work.
//
//   cycles on a real Cortex-M4F ≈ inner-loop instructions × its cycles per instruction
//                                 + all other instructions × 1.3
//     The inner loop is the one formula of every residual (fitness.hpp). Its instruction mix is
//     read from the image's disassembly (arm-none-eabi-objdump) and costed with the Cortex-M4
//     TRM's timings: VSQRT 14 cycles, VFMA/VMLA 3, VLDR/VSTR 2 (no credit for pipelining),
//     taken branch 1 + 2 (pipeline refill), other FP and integer instructions 1. The residuals
//     evaluated come from the host replay of the same run, which counts them. The rest (subset
//     draw, selection, mutation, sorting, the App) is integer code, costed at 1.3 cycles per
//     instruction (loads, stores and branches above 1). Time = cycles / 100 MHz on mps2 (the budget
//     it stands for), / 168 MHz on netduinoplus2 (the STM32F405, --machine netduinoplus2).
//
// With --verify (default) every run's dataset is downloaded and replayed on the host
// (daemon/fastga): the table says whether the result was bit-identical.
#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "ahrs/core/normalise.hpp"
#include "ahrs/fastga/fastga.hpp"
#include "qemu_process.hpp"
#include "replay.hpp"

namespace {

using namespace onboard;
namespace core = ahrs::core;

constexpr double kInstructionsPerUs = 125.0;  // 1000 ns / 2^3 ns
constexpr double kOtherCpi = 1.3;
// The clock the estimated cycles are turned into seconds at: the 100 MHz of the STM32F411-class
// budget mps2 stands for, or the STM32F405's 168 MHz.
double clock_hz(const std::string& machine) { return machine == "netduinoplus2" ? 168e6 : 100e6; }

// Residuals counted by the host replay: every individual × sample the evaluator sees. The
// evaluator's signature is (population, count, <sample arrays>, count_samples, <sums>): the one
// uint32_t after the population count is the number of samples.
uint64_t g_residuals = 0;
core::PopulationEvaluator g_inner = nullptr;

template <class T>
uint64_t samples_of(T v) {
  if constexpr (std::is_same_v<T, uint32_t>) return v;
  else return 0;
}

template <class F>
struct Counting;
template <class... A>
struct Counting<void (*)(const core::Genes*, uint32_t, A...)> {
  static void call(const core::Genes* pop, uint32_t n, A... rest) {
    g_residuals += n * (samples_of(rest) + ...);
    g_inner(pop, n, rest...);
  }
};

// Cycles of one instruction on a Cortex-M4F (see the header).
double cycles_of(const std::string& mnemonic) {
  const auto starts = [&](const char* p) { return mnemonic.rfind(p, 0) == 0; };
  if (starts("vsqrt") || starts("vdiv")) return 14;
  if (starts("vfma") || starts("vfms") || starts("vfnm") || starts("vmla") || starts("vmls") ||
      starts("vnml"))
    return 3;
  if (starts("vldr") || starts("vstr")) return 2;
  if (mnemonic == "b" || starts("b.") || starts("bne") || starts("beq") || starts("bcc") ||
      starts("bcs") || starts("bhi") || starts("bls") || starts("bgt") || starts("blt") ||
      starts("bge") || starts("ble") || starts("bmi") || starts("bpl") || starts("cbz") ||
      starts("cbnz"))
    return 3;
  return 1;
}

struct LoopMix {
  std::vector<std::string> mnemonics;  // the loop body, in order
  double cycles = 0;
};

// The residual loop of the core's scalar evaluator, from the image's disassembly.
LoopMix inner_loop(const std::string& elf) {
  const std::string cmd = "arm-none-eabi-objdump -d --no-show-raw-insn '" + elf + "'";
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen(cmd.c_str(), "r"), ::pclose);
  if (!p) throw ahrs::Error(ahrs::Fault::io, "cannot run arm-none-eabi-objdump");
  std::vector<std::pair<uint32_t, std::string>> body;
  std::vector<std::array<uint32_t, 2>> back_branches;  // {from, to}
  bool in_function = false;
  char line[1024];
  while (std::fgets(line, sizeof line, p.get())) {
    const std::string s(line);
    if (s.find(">:") != std::string::npos) {  // "00010d30 <name>:" starts a function
      in_function = s.find("evaluate_population_scalar") != std::string::npos;
      continue;
    }
    if (!in_function) continue;
    // "   10e5a:\tvldr\ts12, [r1]" and "   10ea6:\tbne.n\t10e5a <...>"
    unsigned addr = 0;
    char mnem[32] = {}, operands[256] = {};
    const int n = std::sscanf(line, " %x: %31s %255[^\n]", &addr, mnem, operands);
    if (n < 2) continue;
    body.emplace_back(addr, mnem);
    unsigned to = 0;
    char lt = 0;
    if (mnem[0] == 'b' && n == 3 && std::sscanf(operands, "%x %c", &to, &lt) == 2 && lt == '<' &&
        to < addr)
      back_branches.push_back({addr, to});
  }
  // The residual loop: the shortest loop with a square root in it (the evaluator also has the
  // loop of the accelerometer term, longer, and the loop over individuals around both).
  LoopMix best;
  for (const auto& b : back_branches) {
    LoopMix mix;
    bool has_sqrt = false;
    for (const auto& [addr, mnem] : body)
      if (addr >= b[1] && addr <= b[0]) {
        mix.mnemonics.push_back(mnem);
        mix.cycles += cycles_of(mnem);
        has_sqrt = has_sqrt || mnem.rfind("vsqrt", 0) == 0;
      }
    if (has_sqrt && (best.mnemonics.empty() || mix.mnemonics.size() < best.mnemonics.size()))
      best = mix;
  }
  if (best.mnemonics.empty())
    throw ahrs::Error(ahrs::Fault::input,
                      "no residual loop found in evaluate_population_scalar of " + elf);
  return best;
}

// What of a preset a row ran: all of it, or (--split) a refined preset's GA alone, or the
// vertical preset without its vertical fit.
enum class Part { whole, ga_only, no_vertical };

struct Row {
  std::string preset;
  Part part = Part::whole;
  std::optional<float> sin_inclination;  // sent with cal_start_vertical
  proto::CalStart start;
  proto::CalResult result;
  uint64_t residuals = 0;
  std::string verify;  // "bit-identical", the first difference, or "-"
  uint32_t stack = 0;
  uint32_t vertical_passes = 0;  // the host replay's (with --verify), both stages
  uint32_t joint_passes = 0;     // of which the joint stage's
};

Row run_preset(const QemuPaths& paths, const std::string& preset, uint32_t generations,
               uint32_t rate_hz, bool verify, double timeout_s, Part part = Part::whole) {
  Row row;
  row.preset = part == Part::ga_only       ? preset + ":ga"
               : part == Part::no_vertical ? preset + ":no-vert"
                                           : preset;
  row.part = part;
  row.start = cal_start_preset(preset, generations);
  if (part == Part::ga_only) {  // the same GA, without the refinement after it
    row.start.method = proto::CalMethod::on_device_ga;
    row.start.refine_iterations = 0;
  }
  const std::optional<float> sin_inclination = preset_sin_inclination(preset);
  if (part != Part::no_vertical) row.sin_inclination = sin_inclination;
  // The vertical preset's board only yaws, within ±2° (bench/limited_rotation's yaw-only wobble).
  std::vector<std::string> args{"--seed", "1"};
  if (sin_inclination) args.insert(args.end(), {"--envelope", "2"});
  QemuBoard board(paths, args);
  Client link(qemu_link_options(board.pty()));
  link.connect();
  if (rate_hz != 100) {
    proto::SetSampleRate r;
    r.rate_hz = static_cast<uint16_t>(rate_hz);
    link.command(r);
  }
  std::fprintf(stderr, "onboard: %s: %u generations of %u x %u on the board...\n", preset.c_str(),
               row.start.generations, row.start.population, row.start.subset);
  row.result = calibrate(link, row.start, row.sin_inclination, timeout_s);
  row.verify = "-";
  const Download d = download(link);
  if (d.crc != row.result.dataset_crc)
    throw ahrs::Error(ahrs::Fault::failed, preset + ": dataset CRC mismatch");
  if (link.dropped_events() > 0)
    std::fprintf(stderr, "onboard: %s: warning: %llu events dropped unread (the queue was full)\n",
                 preset.c_str(), static_cast<unsigned long long>(link.dropped_events()));
  // Counting replay on the host: the residuals of this run (and a first bit-identity check).
  {
    core::Normalisation norm{};
    if (core::normalise_sphere_fit(*d.data, norm) != core::Status::ok)
      throw ahrs::Error(ahrs::Fault::failed, preset + ": host normalisation failed");
    core::GaResult r{};
    g_residuals = 0;
    ahrs::fastga::RunOptions o;
    g_inner = ahrs::fastga::fastest_evaluator().function;
    o.evaluator = {"counting", &Counting<core::PopulationEvaluator>::call};
    o.engine = false;  // the engine has its own evaluation: the count needs GaRun's evaluator
    if (ahrs::fastga::run_ga(*d.data, norm, ga_settings(d.info.settings), r, o) !=
        core::Status::ok)
      throw ahrs::Error(ahrs::Fault::failed, preset + ": host replay failed");
    row.residuals = g_residuals;
  }
  if (verify) {
    const Replay host = replay(d, row.sin_inclination);
    row.vertical_passes = host.vertical.passes;
    row.joint_passes = host.vertical.joint_passes;
    const std::string diff = compare(row.result, host);
    row.verify = diff.empty() ? "bit-identical" : "DIFFERS: " + diff;
  }
  board.stop();
  if (const auto s = board.stack_high_water()) row.stack = s->first;
  return row;
}

// --split: a refined preset's instructions less its GA's alone are the refinement's; a trial and
// the pass at the GA's genes each visit every sample once. The vertical preset's less the same
// run without the vertical fit are the fit's; each of its passes visits every sample once.
void print_split(const std::vector<Row>& rows) {
  for (std::size_t i = 0; i + 1 < rows.size(); ++i) {
    const Row& all = rows[i];
    const Row& part = rows[i + 1];
    if (all.part != Part::whole) continue;
    if (part.part == Part::no_vertical) {
      const double total = static_cast<double>(all.result.elapsed_us) * kInstructionsPerUs;
      const double rest = static_cast<double>(part.result.elapsed_us) * kInstructionsPerUs;
      const double visits = static_cast<double>(all.vertical_passes) * all.result.dataset_count;
      std::printf("%s: GA and refinement %.4g + vertical fit %.4g instructions (%u passes, %u of "
                  "them joint; %.0f per sample visit)\n",
                  all.preset.c_str(), rest, total - rest, all.vertical_passes, all.joint_passes,
                  visits > 0 ? (total - rest) / visits : 0.0);
      continue;
    }
    const Row& ga = part;
    if (ga.part != Part::ga_only) continue;
    const double total = static_cast<double>(all.result.elapsed_us) * kInstructionsPerUs;
    const double ga_i = static_cast<double>(ga.result.elapsed_us) * kInstructionsPerUs;
    const double passes = 1.0 + all.result.refine_trials;
    const double visits = passes * static_cast<double>(all.result.dataset_count);
    std::printf("%s: GA %.4g + refinement %.4g instructions (%u trials, %.0f passes; %.0f per "
                "sample visit)\n",
                all.preset.c_str(), ga_i, total - ga_i,
                static_cast<unsigned>(all.result.refine_trials), passes,
                (total - ga_i) / visits);
  }
}

struct Options {
  std::vector<std::string> presets{"paper", "fast", "small", "refined", "refined+accel"};
  uint32_t generations = 0;
  uint32_t rate_hz = 100;
  bool no_verify = false;
  bool split = false;
  double timeout_s = 1800;
  QemuPaths paths{AHRS_RUN_QEMU, AHRS_FIRMWARE_ELF};
  std::string elf;
};

void add_options(CLI::App& cli, Options& o) {
  cli.add_option("--presets", o.presets,
                 "presets to run: paper (7500 x 32 x 64), fast, small, refined (the default "
                 "on-device method), refined+accel, refined+vert (a board that only yaws, "
                 "within 2 degrees, with cal_start_vertical), paper+accel (the GA alone on the "
                 "accelerometer term's noise-weighted form)")
      ->delimiter(',')
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(kPresetNames),
                                                     std::end(kPresetNames))));
  cli.add_option("--generations", o.generations, "override every preset's generation count");
  cli.add_option("--rate", o.rate_hz, "sensor sample rate of the board during the run, Hz")
      ->check(CLI::Range(1, 1000));
  cli.add_flag("--split", o.split,
               "also run each refined preset's GA alone (refined+vert: without its vertical fit), "
               "and print the refinement's (the vertical fit's) share");
  cli.add_flag("--no-verify", o.no_verify, "skip the bit-identity check of the host replay");
  cli.add_option("--timeout", o.timeout_s, "wall-clock seconds allowed per run");
  cli.add_option("--machine", o.paths.machine,
                 "QEMU board: mps2-an386 or netduinoplus2 (STM32F405)")
      ->check(CLI::IsMember({"mps2-an386", "netduinoplus2"}));
  cli.add_option("--elf", o.elf, "firmware image (default: the machine's image of the build)")
      ->check(CLI::ExistingFile);
  cli.add_option("--run-qemu", o.paths.run_qemu, "scripts/run-qemu")->check(CLI::ExistingFile);
}

// Each preset once, and with --split its GA alone (or without its vertical fit) as well.
std::vector<Row> run_all(const Options& o) {
  std::vector<Row> rows;
  const bool verify = !o.no_verify;
  for (const auto& p : o.presets) {
    rows.push_back(run_preset(o.paths, p, o.generations, o.rate_hz, verify, o.timeout_s));
    if (o.split && rows.back().sin_inclination)
      rows.push_back(run_preset(o.paths, p, o.generations, o.rate_hz, verify, o.timeout_s,
                                Part::no_vertical));
    else if (o.split && rows.back().start.method == proto::CalMethod::on_device_ga_lm)
      rows.push_back(run_preset(o.paths, p, o.generations, o.rate_hz, verify, o.timeout_s,
                                Part::ga_only));
  }
  return rows;
}

void print_table(const Options& o, const LoopMix& loop, const std::vector<Row>& rows) {
  const double clock = clock_hz(o.paths.machine);
  char clock_column[16];
  std::snprintf(clock_column, sizeof clock_column, "s@%.0fMHz", clock / 1e6);
  const double loop_n = static_cast<double>(loop.mnemonics.size());
  std::printf("Cortex-M4F image %s on %s\n", o.paths.elf.c_str(), o.paths.machine.c_str());
  std::printf("inner loop (one residual): %zu instructions, %.0f cycles (%.2f per instruction):",
              loop.mnemonics.size(), loop.cycles, loop.cycles / loop_n);
  std::map<std::string, int> count;
  for (const auto& m : loop.mnemonics) ++count[m];
  for (const auto& [m, n] : count) std::printf(" %s×%d", m.c_str(), n);
  std::printf("\nsample rate during the GA: %u Hz\n\n", o.rate_hz);
  std::printf("%-13s %-13s %10s %12s %14s %9s %8s %10s %12s %9s %7s %6s  %s\n", "preset",
              "gen×pop×sub", "residuals", "fit µs", "instructions", "instr/res", "loop %",
              "other/gen", "est. cycles", clock_column, "stack", "trials", "host replay");
  for (const Row& r : rows) {
    const double instr = static_cast<double>(r.result.elapsed_us) * kInstructionsPerUs;
    const double res = static_cast<double>(r.residuals);
    const double in_loop = res * loop_n;
    const double other = instr > in_loop ? instr - in_loop : 0.0;
    const double cycles = res * loop.cycles + other * kOtherCpi;
    char shape[32];
    std::snprintf(shape, sizeof shape, "%u×%u×%u", r.start.generations, r.start.population,
                  r.start.subset);
    std::printf("%-13s %-13s %10.4g %12llu %14.4g %9.1f %7.1f%% %10.0f %12.4g %9.2f %7u %6u  %s\n",
                r.preset.c_str(), shape, res, static_cast<unsigned long long>(r.result.elapsed_us),
                instr, instr / res, 100.0 * in_loop / instr, other / r.start.generations, cycles,
                cycles / clock, r.stack, static_cast<unsigned>(r.result.refine_trials),
                r.verify.c_str());
  }
  std::printf("\ninstructions = GA µs × 125 (exact with -icount shift=3, ±125); loop %% = "
              "residuals × %zu / instructions; other/gen = the rest (GA bookkeeping, App) per "
              "generation;\ncycles = residuals × %.0f + other instructions × %.1f; stack = "
              "high-water mark in bytes; trials = refinement trials (its passes are in "
              "\"other\");\ntargets: paper preset <= 5e8 instructions, refined <= 5e7\n",
              loop.mnemonics.size(), loop.cycles, kOtherCpi);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"On-board cost of the GA: the Cortex-M4F image under QEMU (-icount shift=3)"};
  Options o;
  add_options(cli, o);
  CLI11_PARSE(cli, argc, argv);
  if (!o.elf.empty())
    o.paths.elf = o.elf;
  else if (o.paths.machine == "netduinoplus2")
    o.paths.elf = AHRS_STM32_FIRMWARE_ELF;
  try {
    const LoopMix loop = inner_loop(o.paths.elf);
    const std::vector<Row> rows = run_all(o);
    print_table(o, loop, rows);
    print_split(rows);
    for (const Row& r : rows)
      if (r.verify.rfind("DIFFERS", 0) == 0) return 1;
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ahrs-onboard-bench: %s\n", e.what());
    return 1;
  }
}
