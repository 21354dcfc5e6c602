#pragma once
// What the identification benches share: `--threads N` (OpenMP's thread count, ignored without
// OpenMP) and writing their JSON.
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace hvt::bench {

/// Takes the value of `--threads` at argv[i + 1] and advances i past it.
inline void TakeThreads(char** argv, int& i) {
  const std::string value = argv[++i];
#ifdef _OPENMP
  omp_set_num_threads(std::stoi(value));
#endif
}

/// Writes `j` to `path`; false (and one stderr line naming the file) if it cannot be written.
inline bool WriteJson(const nlohmann::json& j, const std::string& path) {
  std::ofstream out(path);
  if (out) out << j.dump(2) << '\n';
  if (!out) {
    std::cerr << path << ": cannot open for writing\n";
    return false;
  }
  return true;
}

}  // namespace hvt::bench
