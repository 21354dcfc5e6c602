#pragma once
/// Set HVT_FUZZ_SLOW=1 to print every input that takes more than 200 ms.
/// Deterministic corpus-and-mutation driver for the fuzz entry points (fuzz_entries.hpp), for
/// builds without libFuzzer: every seed file, then `iterations` inputs made from the seeds by
/// 1–3 rounds of byte flips, token inserts, deletions, duplications, splices and truncations,
/// from a fixed-seed std::mt19937_64 (the same inputs on every run and machine).

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace hvt::fuzz {

using Entry = int (*)(const uint8_t*, std::size_t);

inline std::vector<std::string> ReadCorpus(const std::string& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());  // directory order is not deterministic
  std::vector<std::string> out;
  for (const auto& p : files) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    out.push_back(ss.str());
  }
  return out;
}

inline int Feed(Entry entry, const std::string& s) {
  return entry(reinterpret_cast<const uint8_t*>(s.data()), s.size());
}

/// One mutation round of 1–4 edits.
inline std::string Mutate(std::string s, const std::vector<std::string>& corpus,
                          const std::vector<std::string>& tokens, std::mt19937_64& rng) {
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    const std::size_t pos = s.empty() ? 0 : rng() % (s.size() + 1);
    switch (rng() % 8) {
      case 0:
      case 1:
        if (pos < s.size()) s[pos] = static_cast<char>(rng() & 0xff);
        break;
      case 2:
        if (pos < s.size()) s[pos] = static_cast<char>(s[pos] ^ (1u << (rng() % 8)));
        break;
      case 3:
        if (!tokens.empty()) s.insert(pos, tokens[rng() % tokens.size()]);
        break;
      case 4:
        if (pos < s.size()) s.erase(pos, 1 + rng() % 16);
        break;
      case 5: {  // duplicate a chunk
        const std::size_t n = 1 + rng() % 64;
        if (pos < s.size()) s.insert(pos, s.substr(pos, n));
        break;
      }
      case 6: {  // splice in a piece of another seed
        const std::string& o = corpus[rng() % corpus.size()];
        if (!o.empty()) {
          const std::size_t a = rng() % o.size();
          s.insert(pos, o.substr(a, 1 + rng() % 64));
        }
        break;
      }
      default:
        s.resize(pos);
    }
  }
  return s;
}

struct MutationStats {
  int seeds_accepted = 0;
  int accepted = 0;
  int rejected = 0;
};

/// Feeds every seed, then `iterations` mutated inputs. Returns what was accepted.
inline MutationStats RunCorpusAndMutations(Entry entry, const std::vector<std::string>& corpus,
                                           const std::vector<std::string>& tokens, int iterations,
                                           uint64_t seed) {
  MutationStats st;
  for (const auto& c : corpus) st.seeds_accepted += Feed(entry, c) == 0;
  std::mt19937_64 rng(seed);
  for (int i = 0; i < iterations; ++i) {
    std::string s = corpus[static_cast<std::size_t>(i) % corpus.size()];
    const int rounds = 1 + i % 3;
    for (int r = 0; r < rounds; ++r) s = Mutate(std::move(s), corpus, tokens, rng);
    const auto t0 = std::chrono::steady_clock::now();
    (Feed(entry, s) == 0 ? st.accepted : st.rejected) += 1;
    if (std::getenv("HVT_FUZZ_SLOW") != nullptr &&
        std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(200)) {
      std::fprintf(stderr, "slow input %d (%zu bytes): %.200s\n", i, s.size(), s.c_str());
    }
  }
  return st;
}

}  // namespace hvt::fuzz
