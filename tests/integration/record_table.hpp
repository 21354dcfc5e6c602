#pragma once
// A haptic_node record (or any numeric CSV) read by column name, for the integration tests.
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace hvt::testing {

struct Table {
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<double>> rows;
  double at(std::size_t r, const std::string& c) const { return rows[r][col.at(c)]; }
};

/// Rows with as many cells as the header; a shorter row (a record cut by a kill) is skipped.
inline Table ReadCsv(const std::string& path) {
  Table t;
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  {
    std::stringstream ss(line);
    std::string c;
    for (std::size_t i = 0; std::getline(ss, c, ','); ++i) t.col[c] = i;
  }
  while (std::getline(f, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(std::strtod(c.c_str(), nullptr));
    if (v.size() == t.col.size()) t.rows.push_back(std::move(v));
  }
  return t;
}

}  // namespace hvt::testing
