#include "hvt/identification/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "hvt/core/error.hpp"
#include "hvt/core/input_file.hpp"

namespace hvt::identification {
namespace {

using core::InputError;

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Splits one line on commas (no quoting: quoted cells are reported as non-numeric).
void SplitLine(std::string_view line, std::vector<std::string_view>* cells) {
  cells->clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells->push_back(Trim(line.substr(start)));
      return;
    }
    cells->push_back(Trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

using core::Printable;

}  // namespace

int CsvTable::Find(std::string_view name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

const std::vector<double>& CsvTable::Column(std::string_view name) const {
  const int i = Find(name);
  if (i < 0) {
    std::string names;
    for (const auto& h : header) names += (names.empty() ? "" : ",") + Printable(h);
    throw InputError(source + ": missing column '" + std::string(name) + "' (columns: " + names +
                     ")");
  }
  return columns[static_cast<std::size_t>(i)];
}

CsvTable ParseCsv(std::string_view text, const std::string& source) {
  CsvTable table;
  table.source = source;
  std::vector<std::string_view> cells;
  std::size_t pos = 0;
  std::size_t line_no = 0;
  bool have_header = false;
  std::size_t pending_blank = 0;  // blank lines are allowed only at the end
  while (pos <= text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (Trim(line).empty()) {
      if (eol == text.size()) break;
      ++pending_blank;
      continue;
    }
    if (pending_blank > 0) {
      throw InputError(source + ": line " + std::to_string(line_no - 1) +
                       ": empty line inside the data");
    }
    SplitLine(line, &cells);
    if (!have_header) {
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const std::string name(cells[c]);
        if (name.empty()) {
          throw InputError(source + ": header (line " + std::to_string(line_no) + "): column " +
                           std::to_string(c + 1) + " has an empty name");
        }
        if (table.Find(name) >= 0) {
          throw InputError(source + ": header (line " + std::to_string(line_no) +
                           "): duplicate column name '" + Printable(name) + "'");
        }
        table.header.push_back(name);
      }
      table.columns.resize(table.header.size());
      have_header = true;
      continue;
    }
    const std::size_t row = table.rows() + 1;  // 1-based data row
    const std::string where =
        source + ": row " + std::to_string(row) + " (line " + std::to_string(line_no) + ")";
    if (cells.size() != table.header.size()) {
      throw InputError(where + ": has " + std::to_string(cells.size()) + " cells, the header has " +
                       std::to_string(table.header.size()));
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::string_view cell = cells[c];
      const std::string col = "column '" + table.header[c] + "'";
      if (cell.empty()) throw InputError(where + ", " + col + ": empty cell (expected a number)");
      if (cell.front() == '+' && cell.size() > 1 && cell[1] != '-' && cell[1] != '+') {
        cell.remove_prefix(1);  // from_chars does not take a leading '+'
      }
      double value = 0.0;
      const auto res = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      if (res.ec == std::errc::result_out_of_range) {
        throw InputError(where + ", " + col + ": '" + Printable(cells[c]) +
                         "' is out of the range of a double");
      }
      if (res.ec != std::errc() || res.ptr != cell.data() + cell.size()) {
        throw InputError(where + ", " + col + ": '" + Printable(cells[c]) + "' is not a number");
      }
      if (!std::isfinite(value)) {
        throw InputError(where + ", " + col + ": '" + Printable(cells[c]) +
                         "' is not finite (NaN and inf are rejected)");
      }
      table.columns[c].push_back(value);
    }
  }
  if (!have_header) throw InputError(source + ": empty file (expected a header row)");
  if (table.rows() == 0) throw InputError(source + ": no data rows after the header");
  return table;
}

CsvTable ReadCsvFile(const std::string& path) {
  // A directory, a binary file or an unreadable path is one line, never raw bytes.
  return ParseCsv(core::ReadTextFile(path, "CSV file"), path);
}

void WriteCsvFile(const std::string& path, const CsvTable& table) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot open file for writing");
  for (std::size_t c = 0; c < table.header.size(); ++c) out << (c ? "," : "") << table.header[c];
  out << '\n';
  char buf[64];
  for (std::size_t r = 0; r < table.rows(); ++r) {
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      const auto res = std::to_chars(buf, buf + sizeof(buf), table.columns[c][r]);
      if (c) out << ',';
      out.write(buf, res.ptr - buf);
    }
    out << '\n';
  }
  if (!out) throw InputError(path + ": write failed");
}

}  // namespace hvt::identification
