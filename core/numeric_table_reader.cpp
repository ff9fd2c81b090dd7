#include "core/numeric_table_reader.h"

#include <memory>

#include "core/line_reader.h"
#include "core/text_parsing.h"

namespace hslam {

Status ReadNumericTable(
    const std::string& path, int columns, const std::string& column_names,
    const std::string& what_plural,
    const std::function<Status(const double* values, const std::string& where)>& row) {
  constexpr int kMaxColumns = 16;
  if (columns < 1 || columns > kMaxColumns)
    return Status::Internal("ReadNumericTable: bad column count");
  std::unique_ptr<LineReader> reader;
  Status status = LineReader::Open(path, &reader);
  if (!status.ok()) return status;
  std::string_view line;
  Tokens tokens;
  double values[kMaxColumns];
  int rows = 0;
  while (reader->Next(&line)) {
    Tokenize(line, &tokens);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const std::string where = path + ":" + std::to_string(reader->line_number()) + ": ";
    if (static_cast<int>(tokens.size()) != columns)
      return Status::InvalidInput(where + "expected " + std::to_string(columns) + " values (" +
                                  column_names + "), got " + std::to_string(tokens.size()));
    for (int i = 0; i < columns; ++i)
      if (!ParseFiniteDouble(tokens[i], &values[i]))
        return Status::InvalidInput(where + "not a finite number: '" + std::string(tokens[i]) +
                                    "'");
    status = row(values, where);
    if (!status.ok()) return status;
    ++rows;
  }
  if (!reader->status().ok()) return reader->status();
  if (rows == 0) return Status::InvalidInput(path + ": no " + what_plural + " in file");
  return Status::Ok();
}

}  // namespace hslam
