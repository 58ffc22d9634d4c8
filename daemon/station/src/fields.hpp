// StationResult as a row of columns: the one table of field names that the SQL stores, the
// spool and the JSON share (the columns are migrations/001's, arrays spread over one column per
// element so that every figure is queryable).
#pragma once
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "ahrs/station/result.hpp"

namespace ahrs::station {

// A column's value: NULL, text or a real.
using Cell = std::variant<std::monostate, std::string, double>;

enum class ColumnType { text, real };

struct Column {
  std::string name;
  ColumnType type;
};

// Every column of station_runs, in the order to_cells and from_cells use.
const std::vector<Column>& result_columns();

// "run_id, batch_id, ...": the column list of an INSERT or SELECT.
std::string column_list();

std::vector<Cell> to_cells(const StationResult& r);
// Inverse of to_cells; an array is present only when all its columns are.
StationResult from_cells(const std::vector<Cell>& cells);

// The text and optional-real members by name (the JSON form uses them too).
struct TextField {
  const char* name;
  std::string StationResult::*member;
};
struct RealField {
  const char* name;
  std::optional<double> StationResult::*member;
};
const std::vector<TextField>& text_fields();
const std::vector<RealField>& real_fields();

// The column names of the two arrays, element by element.
const std::vector<std::string>& hard_iron_columns();  // hard_iron_x_ut ...
const std::vector<std::string>& soft_iron_columns();  // soft_iron_11 ... soft_iron_33

}  // namespace ahrs::station
