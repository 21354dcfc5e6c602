#pragma once
// `--threads N` of the identification benches: OpenMP's thread count (ignored without OpenMP).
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

}  // namespace hvt::bench
