#include "ahrs/hostcal/result.hpp"

#include "ahrs/error.hpp"

namespace ahrs::hostcal {

using json = nlohmann::ordered_json;

json fit_result_json(const FitReport& r) {
  const Correction in = genes_to_input(r.genes, r.norm, r.unit);
  json centre = json::array(), centre_counts = json::array();
  for (int j = 0; j < 3; ++j) {
    centre.push_back(static_cast<double>(r.norm.centre[j]) * r.unit);
    centre_counts.push_back(static_cast<double>(r.norm.centre[j]));
  }
  json k = json::array();
  for (const Vec3d& row : in.K) k.push_back(json::array({row[0], row[1], row[2]}));
  json out{
      {"method", r.method},
      {"status", "ok"},
      {"solution", r.genes},
      {"normalisation",
       {{"centre", centre},
        {"scale", static_cast<double>(r.norm.scale) * r.unit},
        {"centre_counts", centre_counts},
        {"scale_counts", static_cast<double>(r.norm.scale)},
        {"unit_per_count", r.unit},
        {"source", r.field_given ? "field" : "sphere_fit"}}},
      {"bias", in.bias},
      {"K", k},
      {"fitness",
       {{"sse", static_cast<double>(r.fitness.sse)},
        {"rms", static_cast<double>(r.fitness.rms)},
        {"mean_abs", static_cast<double>(r.fitness.mean_abs)}}},
      {"samples", r.samples},
      {"input_samples", r.input_samples},
      {"generations", r.generations},
      {"seed", r.seed},
      {"elapsed_ms", r.elapsed_ms},
  };
  for (const auto& [key, value] : r.extra.items()) {
    if (out.contains(key))
      throw Error(Fault::internal, "method field '" + key + "' replaces a standard one");
    out[key] = json(value);
  }
  return out;
}

}  // namespace ahrs::hostcal
