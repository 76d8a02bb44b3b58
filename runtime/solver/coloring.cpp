#include "runtime/solver/coloring.h"

#include <cstdint>

namespace drape::runtime {

template <size_t K>
ColouredOrder colour_constraints(const std::vector<std::array<int, K>>& sets, int num_particles) {
  constexpr int kWords = 4;  // 256 colours
  std::vector<std::array<std::uint64_t, kWords>> used(static_cast<size_t>(num_particles),
                                                      std::array<std::uint64_t, kWords>{});
  std::vector<int> colour(sets.size(), -1);
  int max_colour = -1;
  bool serial = false;
  for (size_t i = 0; i < sets.size(); ++i) {
    // The lowest colour none of its particles has: a word of 64 colours at
    // a time, the next only when that one is full (most constraints find
    // theirs in the first).
    int c = -1;
    for (int w = 0; w < kWords && c < 0; ++w) {
      std::uint64_t taken = 0;
      for (int p : sets[i])
        if (p >= 0) taken |= used[static_cast<size_t>(p)][static_cast<size_t>(w)];
      if (const std::uint64_t free_bits = ~taken; free_bits != 0) c = w * 64 + __builtin_ctzll(free_bits);
    }
    if (c < 0) {
      serial = true;
      continue;
    }
    colour[i] = c;
    if (c > max_colour) max_colour = c;
    for (int p : sets[i]) {
      if (p < 0) continue;
      used[static_cast<size_t>(p)][static_cast<size_t>(c / 64)] |= std::uint64_t{1} << (c % 64);
    }
  }
  const int groups = max_colour + 1 + (serial ? 1 : 0);
  ColouredOrder out;
  out.offsets.assign(static_cast<size_t>(groups) + 1, 0);
  for (size_t i = 0; i < sets.size(); ++i) {
    const int g = colour[i] < 0 ? groups - 1 : colour[i];
    ++out.offsets[static_cast<size_t>(g) + 1];
  }
  for (int g = 0; g < groups; ++g) out.offsets[static_cast<size_t>(g) + 1] += out.offsets[static_cast<size_t>(g)];
  out.order.resize(sets.size());
  std::vector<int> cursor(out.offsets.begin(), out.offsets.end() - 1);
  for (size_t i = 0; i < sets.size(); ++i) {
    const int g = colour[i] < 0 ? groups - 1 : colour[i];
    out.order[static_cast<size_t>(cursor[static_cast<size_t>(g)]++)] = static_cast<int>(i);
  }
  out.last_is_serial = serial;
  return out;
}

template ColouredOrder colour_constraints<2>(const std::vector<std::array<int, 2>>&, int);
template ColouredOrder colour_constraints<3>(const std::vector<std::array<int, 3>>&, int);
template ColouredOrder colour_constraints<4>(const std::vector<std::array<int, 4>>&, int);

}  // namespace drape::runtime
