#pragma once
// Internal: the portable SIMD vocabulary of the matchers — GCC/Clang vector extensions — and the machinery that
// compiles a hot function for several instruction sets and picks one at run time.
//
// `TMTRACK_SIMD_CLONES` compiles a function for AVX2 and for the x86-64 baseline; the loader picks one. (An AVX-512
// variant with 32 lanes was measured slower on AMD Zen 5: the unaligned 64-byte loads of ring pixels always split
// cache lines.)
// Functions taking or returning vector types by value must be inlined (always_inline) so that the ABI never
// depends on the instruction set.

#include <cstdint>
#include <cstring>
#include <utility>

#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__)
#define TMTRACK_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
// A function written twice, once with AVX2 intrinsics (`TMTRACK_SIMD_AVX2`, inside `#if TMTRACK_SIMD_DISPATCH`) and
// once portably (`TMTRACK_SIMD_DEFAULT`): the loader picks one, as for the clones.
#define TMTRACK_SIMD_DISPATCH 1
#define TMTRACK_SIMD_DEFAULT __attribute__((target("default")))
#define TMTRACK_SIMD_AVX2 __attribute__((target("avx2")))
#else
#define TMTRACK_SIMD_CLONES
#define TMTRACK_SIMD_DISPATCH 0
#define TMTRACK_SIMD_DEFAULT
#endif

namespace tmtrack::simd {

/// Vector types for kernels that handle L positions at once: `U16` holds L ring sums; the 32-bit types hold half of
/// them (two per L positions), the 64-bit type a quarter. Spelled out per L (GCC ignores vector_size with a
/// template-dependent size); only L = 16 exists today.
template <int L>
struct Lanes;

template <>
struct Lanes<16> {
  static constexpr int lanes = 16;
  using U16 = std::uint16_t __attribute__((vector_size(32)));
  using U16Half = std::uint16_t __attribute__((vector_size(16)));
  using U32 = std::uint32_t __attribute__((vector_size(32)));
  using U32Half = std::uint32_t __attribute__((vector_size(16)));
  using F32 = float __attribute__((vector_size(32)));
  using F32Half = float __attribute__((vector_size(16)));
  using F64 = double __attribute__((vector_size(32)));
};

/// Unaligned load of a vector from `p`.
template <class V, class T>
[[gnu::always_inline]] inline void load(V& v, const T* p) {
  std::memcpy(&v, p, sizeof v);
}

/// The low and high halves of `v` (each half as many lanes). Shuffles, not memcpy through memory: a vector
/// stored whole and reloaded in halves, or stored in halves and reloaded whole, stalls on store forwarding
/// (measured: the gradient's two 4-lane square roots joined through memory ran 4× slower than the arithmetic).
template <class Half, class V>
[[gnu::always_inline]] inline void split(const V& v, Half& low, Half& high) {
  static_assert(2 * sizeof(Half) == sizeof(V));
  constexpr std::size_t n = sizeof(Half) / sizeof(v[0]);
  [&]<std::size_t... I>(std::index_sequence<I...>) [[gnu::always_inline]] {
    low = __builtin_shufflevector(v, v, I...);
    high = __builtin_shufflevector(v, v, (I + n)...);
  }(std::make_index_sequence<n>{});
}

/// The vector whose low half is `low` and high half `high`.
template <class V, class Half>
[[gnu::always_inline]] inline void join(const Half& low, const Half& high, V& v) {
  static_assert(2 * sizeof(Half) == sizeof(V));
  [&]<std::size_t... I>(std::index_sequence<I...>) [[gnu::always_inline]] {
    v = __builtin_shufflevector(low, high, I...);
  }(std::make_index_sequence<2 * sizeof(Half) / sizeof(low[0])>{});
}

/// True when any lane of the comparison mask `m` is set.
template <class M>
[[gnu::always_inline]] inline bool any(const M& m) {
  constexpr int words = sizeof(M) / sizeof(std::uint64_t);
  std::uint64_t w[words];
  std::memcpy(w, &m, sizeof m);
  std::uint64_t acc = 0;
  for (int i = 0; i < words; ++i) acc |= w[i];
  return acc != 0;
}

/// 1 / √x lane by lane: the classic bit-level first guess refined by three Newton steps (relative error below 1e-7,
/// float precision), without a vector square root. `x` must be positive and normal. F is a float vector, U the
/// unsigned vector of the same size.
template <class F, class U>
[[gnu::always_inline]] inline void inverse_sqrt(const F& x, F& out) {
  static_assert(sizeof(F) == sizeof(U));
  U bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = 0x5f3759dfu - (bits >> 1);
  F y;
  std::memcpy(&y, &bits, sizeof y);
  const F half = x * 0.5f;
  for (int i = 0; i < 3; ++i) y = y * (1.5f - half * y * y);
  out = y;
}

// 8-lane float types used by the per-position kernels.
using F32V = float __attribute__((vector_size(32)));
using I32V = std::int32_t __attribute__((vector_size(32)));
using U32V = std::uint32_t __attribute__((vector_size(32)));
using U16H = std::uint16_t __attribute__((vector_size(16)));

}  // namespace tmtrack::simd
