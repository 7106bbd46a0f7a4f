#pragma once
// Counter-based randomness: a draw is a function of (seed, counter) alone, so any part of a
// computation can be redone or split across threads and give the same bits.
#include <cstdint>

namespace afford {

// splitmix64: the finaliser of z + the golden-ratio increment; a bijection of 64 bits.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace afford
