// StationResult as JSON: the batch folder's boards/SERIAL/result.json and the spool's files.
// Keys are result.hpp's field names; the arrays are JSON arrays; an absent optional is null.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "ahrs/station/result.hpp"

namespace ahrs::station {

nlohmann::json result_to_json(const StationResult& r);

// Reads what result_to_json writes. A missing key is an empty text or an absent figure;
// step_times_json may be given as an object. Throws ahrs::Error (input) "WHERE: key: what"
// on a value of the wrong type (`where` names the file).
StationResult result_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace ahrs::station
