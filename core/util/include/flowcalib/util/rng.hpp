#pragma once
// A small, portable random generator (xoshiro256**) so that a seed gives the same numbers
// on every standard library; seeds of sub-streams come from mix().
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <string>
#include <string_view>
#include <vector>

namespace flowcalib {

// SplitMix64 of a combination: a well-spread seed for a sub-stream (scene, sample, ...).
constexpr std::uint64_t mix(std::uint64_t a, std::uint64_t b = 0) {
  std::uint64_t z = a + 0x9e3779b97f4a7c15ULL * (b + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
constexpr std::uint64_t hash_string(std::string_view s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const char c : s) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  return h;
}
// A hash as 16 lowercase hex digits (cache folder names, library identities).
inline std::string hash_hex(std::uint64_t h) {
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, h >>= 4) out[static_cast<std::size_t>(i)] = "0123456789abcdef"[h & 15];
  return out;
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    for (auto& s : s_) s = seed = mix(seed);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  bool chance(double p) { return uniform() < p; }
  int integer(int lo, int hi) { return lo + static_cast<int>(uniform() * (hi - lo + 1)); }  // [lo, hi]
  double normal() {
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

// `count` distinct indices of [0, population), in draw order (partial Fisher-Yates); all of
// them, in order, when count >= population.
inline std::vector<std::ptrdiff_t> draw_indices(std::ptrdiff_t population, std::ptrdiff_t count, Rng& rng) {
  std::vector<std::ptrdiff_t> idx(static_cast<std::size_t>(population));
  std::iota(idx.begin(), idx.end(), std::ptrdiff_t{0});
  if (count >= population) return idx;
  for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i)
    std::swap(idx[i], idx[i + static_cast<std::size_t>(rng.uniform() * static_cast<double>(idx.size() - i))]);
  idx.resize(static_cast<std::size_t>(count));
  return idx;
}

}  // namespace flowcalib
