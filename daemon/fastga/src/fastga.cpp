#include "ahrs/fastga/fastga.hpp"

#include "engine.hpp"
#include "lanes.hpp"

namespace ahrs::fastga {

std::vector<Evaluator> available_evaluators() {
  std::vector<Evaluator> out{{"scalar", core::evaluate_population_scalar}};
#if defined(__x86_64__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    out.push_back({"avx2", detail::eval_avx2});
  if (__builtin_cpu_supports("avx512f")) out.push_back({"avx512", detail::eval_avx512});
#endif
  return out;
}

Evaluator fastest_evaluator() { return available_evaluators().back(); }

namespace {
bool cpu_has_avx512f() {
#if defined(__x86_64__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}
}  // namespace

bool uses_engine(const core::GaSettings& settings, const RunOptions& options) {
  static const bool avx512 = cpu_has_avx512f();
  return options.engine && options.sample_table && avx512 && detail::engine_supports(settings);
}

const char* path_name(const core::GaSettings& settings, const RunOptions& options) {
  return uses_engine(settings, options) ? "engine-avx512" : options.evaluator.name;
}

core::Status run_ga(const core::Dataset& data, const core::Normalisation& norm,
                    const core::GaSettings& settings, core::GaResult& out,
                    const RunOptions& options) {
  std::vector<core::Vec3f> field, gravity;
  if (options.sample_table) {
    field.resize(data.count);
    core::dataset_normalised(data, norm, field.data());
    if (settings.dip_weight > 0.0f) {
      gravity.resize(data.count);
      core::dataset_gravity(data, settings.accel_tolerance, gravity.data());
    }
    if (uses_engine(settings, options))
      return detail::run_engine_avx512(data, norm, settings, field.data(),
                                       gravity.empty() ? nullptr : gravity.data(), out);
  }
  auto run = std::make_unique<core::GaRun>();  // ~15 KB: not for the stack
  if (options.sample_table)
    run->set_sample_table(field.data(), gravity.empty() ? nullptr : gravity.data());
  run->set_evaluator(options.evaluator.function);
  const core::Status st = run->start(data, norm, settings);
  if (st != core::Status::ok) return st;
  while (!run->step(1000)) {
  }
  return run->finish(out);
}

}  // namespace ahrs::fastga
