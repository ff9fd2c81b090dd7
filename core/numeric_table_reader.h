#ifndef HSLAM_CORE_NUMERIC_TABLE_READER_H_
#define HSLAM_CORE_NUMERIC_TABLE_READER_H_

#include <functional>
#include <string>

#include "core/status.h"

namespace hslam {

// Reads a text table of finite numbers (plain, .gz or .bz2): every line that is not blank
// and does not start with '#' must hold exactly `columns` numbers (at most 16). Calls
// `row(values, where)` for each, where `where` is "file:line: " for the callback's own
// errors; stops at the first failed row. A file without rows is an error naming
// `what_plural` ("no relations in file"). `column_names` appears in the count error.
Status ReadNumericTable(
    const std::string& path, int columns, const std::string& column_names,
    const std::string& what_plural,
    const std::function<Status(const double* values, const std::string& where)>& row);

}  // namespace hslam

#endif  // HSLAM_CORE_NUMERIC_TABLE_READER_H_
