// libFuzzer: the JSON files the daemon and magcal read back (a board's truth.json; run records
// go through the same nlohmann parser). Any bytes: a Truth with finite values, or ahrs::Error.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/truth.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    const ahrs::hostcal::Truth t = ahrs::hostcal::truth_from_json(j, "fuzz.json");
    // Written back and read again, it is the same truth.
    const ahrs::hostcal::Truth again =
        ahrs::hostcal::truth_from_json(nlohmann::json::parse(ahrs::hostcal::truth_to_json(t).dump()), "again");
    if (ahrs::hostcal::truth_to_json(again).dump() != ahrs::hostcal::truth_to_json(t).dump())
      std::abort();
  } catch (const ahrs::Error&) {
  }
  return 0;
}
