#pragma once
/// Numeric CSV tables for identification trials: one header row of column names, then one row
/// of numbers per sample (comma separated; spaces around cells ignored; CRLF accepted; empty
/// lines at the end ignored). Every cell must be a finite number.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace hvt::identification {

/// A parsed table, column-major. `source` is the file name used in error messages.
struct CsvTable {
  std::string source;
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;  ///< columns[c][r], r = data row (0-based)

  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  /// Index of the named column or -1.
  int Find(std::string_view name) const;
  /// The named column. Throws core::InputError "<source>: missing column '<name>' (columns: …)".
  const std::vector<double>& Column(std::string_view name) const;
};

/// Parses CSV text. Throws core::InputError naming `source`, the 1-based data row (the header
/// is line 1, data row r is line r+1) and the column for: an empty file, an empty or duplicate
/// column name, a row with the wrong number of cells, a non-numeric cell, NaN or ±inf, or no
/// data rows.
[[nodiscard]] CsvTable ParseCsv(std::string_view text, const std::string& source);

/// Reads and parses a file. Throws core::InputError if it cannot be opened, or as ParseCsv.
[[nodiscard]] CsvTable ReadCsvFile(const std::string& path);

/// Writes a table (header + rows) with 17 significant digits. Throws core::InputError if the
/// file cannot be written.
void WriteCsvFile(const std::string& path, const CsvTable& table);

}  // namespace hvt::identification
