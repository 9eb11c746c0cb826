#include "tmtrack/match/ring_matcher.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "match/gradient.hpp"
#include "match/simd.hpp"
#include "match/subpixel.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/match/similarity.hpp"

namespace tmtrack {

template <>
std::span<const std::string_view> enum_names<SearchStrategy>() {
  static constexpr std::array<std::string_view, 2> names = {"exhaustive", "coarse_to_fine"};
  return names;
}

void SearchOptions::validate() const {
  require(coarse_step >= 0, "coarse_step", coarse_step, ">= 0 (0 = automatic)");
  require(coarse_candidates >= 1, "coarse_candidates", coarse_candidates, ">= 1");
  require(matches >= 1, "matches", matches, ">= 1");
}

template <>
std::span<const std::string_view> enum_names<FineSquare>() {
  static constexpr std::array<std::string_view, 2> names = {"two_steps", "one_step"};
  return names;
}

bool same_place(const MatchResult& a, const MatchResult& b, int size) {
  return std::max(std::abs(a.top_left.x - b.top_left.x), std::abs(a.top_left.y - b.top_left.y)) <= size / 2;
}

int automatic_coarse_step(int size) { return std::max(2, static_cast<int>(std::lround(size / 8.0))); }

namespace {

using simd::F32V;
using simd::I32V;
using simd::Lanes;

/// The most positions one stage-1 call handles.
constexpr int kMaxLanes = 16;
constexpr float kInf = std::numeric_limits<float>::infinity();
/// After how many rings the early termination starts testing the partial cost (the innermost rings are tiny).
constexpr int kFirstExitRing = 3;

void check_image(const cv::Mat& grey, const char* what) {
  if (grey.empty() || grey.channels() != 1 || (grey.depth() != CV_8U && grey.depth() != CV_32F)) {
    throw Error(std::string(what) + ": expected a non-empty single-channel CV_8U or CV_32F image");
  }
}

/// Throws unless the N×N square at `top_left` lies inside `grey`.
void check_fits(const cv::Mat& grey, cv::Point top_left, int n, const char* what) {
  if (top_left.x < 0 || top_left.y < 0 || top_left.x + n > grey.cols || top_left.y + n > grey.rows) {
    throw Error(std::string(what) + ": the square at (" + std::to_string(top_left.x) + "," +
                std::to_string(top_left.y) + ") does not fit the " + std::to_string(grey.cols) + "x" +
                std::to_string(grey.rows) + " image");
  }
}

/// One row of the disc as prefix-sum indices relative to a position: the run is [first, end) of row offset `row`.
struct DiscRun {
  std::int32_t row = 0;
  std::int32_t first = 0;
  std::int32_t end = 0;
};

/// What the kernels read. Buffers are laid out so that position (x, y) of the region starts at y·stride + x.
struct KernelInput {
  std::array<const std::uint16_t*, 2> value{};  // grey, gradient levels
  std::array<const std::uint16_t*, 2> sum{};    // per-row prefix sums of the values, modulo 2^16
  const std::uint32_t* sum_sq = nullptr;        // per-row prefix sums of the squared grey values
  std::ptrdiff_t stride = 0;                    // of `value`
  std::ptrdiff_t prefix_stride = 0;             // of `sum`, `sum_sq`
  int group_rows = 1;                           // disc rows whose run sums together stay below 2^16
  const std::int32_t* offsets = nullptr;        // disc pixels in ring order, dy·stride + dx
  const std::int32_t* ring_begin = nullptr;     // ring k = offsets[ring_begin[k], ring_begin[k+1])
  int rings = 0;
  const float* inv_count = nullptr;               // 1 / N_k
  std::array<const float*, 2> weight{};           // W_c · w_k
  std::array<const float*, 2> template_mean{};    // μ̂_k of the template
  std::array<const float*, 2> template_dipole{};  // â_k of the template
  const DiscRun* disc = nullptr;
  int disc_rows = 0;
  int disc_pixels = 0;
  // Rings summed as a difference of discs (see stage1_body): the row runs of the disc of rings 0..k are
  // nested[nested_begin[k], nested_begin[k+1]), none when ring k's own pixels are fewer reads.
  const DiscRun* nested = nullptr;
  const std::int32_t* nested_begin = nullptr;
  // The dipole kernel's tables: rings padded with zero weights to whole 8-lane vectors.
  const std::int32_t* dipole_offsets = nullptr;
  const std::int32_t* dipole_begin = nullptr;  // ring k = [dipole_begin[k], dipole_begin[k+1])
  const float* dipole_cosine = nullptr;
  const float* dipole_sine = nullptr;
};

/// Per-lane results of stage 1.
struct LaneStats {
  alignas(64) std::array<float, kMaxLanes> cost{};
  alignas(64) std::array<std::array<float, kMaxLanes>, 2> inv_contrast{};
};

/// Grey channel (standardised) for L/2 positions: disc mean m and 1 / max(σ, kRingMinContrast) from the disc sums
/// s and sums of squares q. The variance (n·q − s²) / n² is exact in double (both terms stay below 2^53 for 8-bit
/// data and discs up to 10^5 pixels); the square root is `simd::inverse_sqrt` (float precision).
template <class T>
[[gnu::always_inline]] inline void standardised_moments(const typename T::U32& s, const typename T::U32& q,
                                                        double n, typename T::F32& mean, typename T::F32& inv) {
  using F64 = typename T::F64;
  using F32 = typename T::F32;
  using F32Half = typename T::F32Half;
  typename T::U32Half s_lo, s_hi, q_lo, q_hi;
  simd::split(s, s_lo, s_hi);
  simd::split(q, q_lo, q_hi);
  const F64 s0 = __builtin_convertvector(s_lo, F64), s1 = __builtin_convertvector(s_hi, F64);
  const F64 q0 = __builtin_convertvector(q_lo, F64), q1 = __builtin_convertvector(q_hi, F64);
  const double inv_n2 = 1.0 / (n * n);
  F64 v0 = (q0 * n - s0 * s0) * inv_n2;
  F64 v1 = (q1 * n - s1 * s1) * inv_n2;
  v0 = v0 < 0.0 ? F64{} : v0;
  v1 = v1 < 0.0 ? F64{} : v1;
  simd::join(__builtin_convertvector(s0 * (1.0 / n), F32Half), __builtin_convertvector(s1 * (1.0 / n), F32Half), mean);
  F32 var;
  simd::join(__builtin_convertvector(v0, F32Half), __builtin_convertvector(v1, F32Half), var);
  constexpr auto floor = static_cast<float>(kRingMinContrast * kRingMinContrast);
  simd::inverse_sqrt<F32, typename T::U32>(var < floor ? F32{} + 1.0f : var, inv);
  inv = var < floor ? F32{} + static_cast<float>(1.0 / kRingMinContrast) : inv;
}

/// Gradient channel (relative) for L/2 positions: disc mean m and 1 / max(m, kRingMinContrast) from the disc sums.
template <class T>
[[gnu::always_inline]] inline void relative_moments(const typename T::U32& s, double n, typename T::F32& mean,
                                                    typename T::F32& inv) {
  using F64 = typename T::F64;
  using F32Half = typename T::F32Half;
  typename T::U32Half s_lo, s_hi;
  simd::split(s, s_lo, s_hi);
  F64 m0 = __builtin_convertvector(s_lo, F64) * (1.0 / n), m1 = __builtin_convertvector(s_hi, F64) * (1.0 / n);
  simd::join(__builtin_convertvector(m0, F32Half), __builtin_convertvector(m1, F32Half), mean);
  m0 = m0 < kRingMinContrast ? F64{} + kRingMinContrast : m0;
  m1 = m1 < kRingMinContrast ? F64{} + kRingMinContrast : m1;
  simd::join(__builtin_convertvector(1.0 / m0, F32Half), __builtin_convertvector(1.0 / m1, F32Half), inv);
}

/// Disc mean and 1 / scale of channel c for the L positions starting at prefix offset `at`. Disc sums come from the
/// 16-bit prefix sums: a run's sum is exact modulo 2^16 because it is below 2^16, and `group_rows` runs are added
/// in 16 bits before widening. Squares (grey only) come from the 32-bit prefix sums.
template <class T>
[[gnu::always_inline]] inline void channel_moments(const KernelInput& in, std::size_t c, std::ptrdiff_t at,
                                                   std::array<typename T::F32, 2>& mean,
                                                   std::array<typename T::F32, 2>& inv) {
  using U16 = typename T::U16;
  using U32 = typename T::U32;
  const auto n = static_cast<double>(in.disc_pixels);
  const std::uint16_t* p = in.sum[c] + at;
  U32 s0 = {}, s1 = {};
  for (int r0 = 0; r0 < in.disc_rows; r0 += in.group_rows) {
    const int r1 = std::min(r0 + in.group_rows, in.disc_rows);
    U16 acc = {};
    for (int r = r0; r < r1; ++r) {
      const DiscRun run = in.disc[r];
      U16 a, b;
      simd::load(a, p + run.row + run.end);
      simd::load(b, p + run.row + run.first);
      acc += a - b;
    }
    typename T::U16Half lo, hi;
    simd::split(acc, lo, hi);
    s0 += __builtin_convertvector(lo, U32);
    s1 += __builtin_convertvector(hi, U32);
  }
  if (c != 0) {
    relative_moments<T>(s0, n, mean[0], inv[0]);
    relative_moments<T>(s1, n, mean[1], inv[1]);
    return;
  }
  const std::uint32_t* pq = in.sum_sq + at;
  U32 q0 = {}, q1 = {};
  for (int r = 0; r < in.disc_rows; ++r) {
    const DiscRun run = in.disc[r];
    U32 a, b;
    simd::load(a, pq + run.row + run.end);
    simd::load(b, pq + run.row + run.first);
    q0 += a - b;
    simd::load(a, pq + run.row + run.end + T::lanes / 2);
    simd::load(b, pq + run.row + run.first + T::lanes / 2);
    q1 += a - b;
  }
  standardised_moments<T>(s0, q0, n, mean[0], inv[0]);
  standardised_moments<T>(s1, q1, n, mean[1], inv[1]);
}

/// Adds w·|(f/N − m)·inv − t| of one ring to L/2 lanes.
template <class F>
[[gnu::always_inline]] inline void ring_term(const F& f, float inv_count, const F& mean, const F& inv, float target,
                                             float weight, F& partial) {
  F d = (f * inv_count - mean) * inv - target;
  d = d < 0.0f ? -d : d;
  partial += weight * d;
}

/// Stage 1 for the L positions x0 .. x0+L−1 of row y: per channel (grey first, W1 is the larger weight), the disc
/// statistics, then the rings from the centre out, accumulating the mean part of the cost,
/// Σ_c W_c Σ_k w_k |μ̂_k − μ̂_k(template)|. Returns false as soon as no lane can end below `bound` (early
/// termination: every later term is ≥ 0), which usually happens before the gradient is even looked at. `init` is 0
/// for lanes to evaluate and +∞ for lanes to ignore. `Wide` accumulates ring sums in 32 bits (rings > 257 pixels).
template <class T, bool Wide>
[[gnu::always_inline]] inline bool stage1_body(const KernelInput& in, int y, int x0, float bound, const float* init,
                                               LaneStats& out) {
  using F32 = typename T::F32;
  using U32 = typename T::U32;
  constexpr int half = T::lanes / 2;
  F32 partial0, partial1;
  simd::load(partial0, init);
  simd::load(partial1, init + half);
  for (std::size_t c = 0; c < 2; ++c) {
    std::array<F32, 2> mean, inv;
    channel_moments<T>(in, c, y * in.prefix_stride + x0, mean, inv);
    std::memcpy(out.inv_contrast[c].data(), &inv[0], sizeof(F32));
    std::memcpy(out.inv_contrast[c].data() + half, &inv[1], sizeof(F32));
    const std::uint16_t* base = in.value[c] + y * in.stride + x0;
    const std::uint16_t* prefix = in.sum[c] + y * in.prefix_stride + x0;
    const float* target = in.template_mean[c];
    const float* weight = in.weight[c];
    typename T::U16 inner = {};  // the sum of the rings so far, modulo 2^16 (narrow kernel only)
    for (int k = 0; k < in.rings; ++k) {
      F32 f0, f1;
      if constexpr (Wide) {
        U32 a0 = {}, a1 = {};
        for (int j = in.ring_begin[k]; j < in.ring_begin[k + 1]; ++j) {
          typename T::U16Half h;
          simd::load(h, base + in.offsets[j]);
          a0 += __builtin_convertvector(h, U32);
          simd::load(h, base + in.offsets[j] + half);
          a1 += __builtin_convertvector(h, U32);
        }
        f0 = __builtin_convertvector(a0, F32);
        f1 = __builtin_convertvector(a1, F32);
      } else {
        // Two accumulators: the adds do not wait for each other, so loads issue back to back.
        typename T::U16 a = {}, b = {};
        const int run_begin = in.nested_begin[k], run_end = in.nested_begin[k + 1];
        if (run_begin < run_end) {
          // The ring as the disc of rings 0..k less the rings inside it, the disc's row runs from the 16-bit prefix
          // sums: two reads a row instead of one a pixel. Every sum is modulo 2^16 and the ring's is below 2^16,
          // so it comes out exact, the same integer as its pixels'.
          for (int j = run_begin; j < run_end; ++j) {
            const DiscRun run = in.nested[j];
            typename T::U16 v, w;
            simd::load(v, prefix + run.row + run.end);
            simd::load(w, prefix + run.row + run.first);
            a += v;
            b += w;
          }
          a -= b + inner;
        } else {
          int j = in.ring_begin[k];
          const int end = in.ring_begin[k + 1];
          for (; j + 2 <= end; j += 2) {
            typename T::U16 v, w;
            simd::load(v, base + in.offsets[j]);
            simd::load(w, base + in.offsets[j + 1]);
            a += v;
            b += w;
          }
          if (j < end) {
            typename T::U16 v;
            simd::load(v, base + in.offsets[j]);
            a += v;
          }
          a += b;
        }
        inner += a;
        typename T::U16Half lo, hi;
        simd::split(a, lo, hi);
        f0 = __builtin_convertvector(lo, F32);
        f1 = __builtin_convertvector(hi, F32);
      }
      ring_term(f0, in.inv_count[k], mean[0], inv[0], target[k], weight[k], partial0);
      ring_term(f1, in.inv_count[k], mean[1], inv[1], target[k], weight[k], partial1);
      if (k + 1 >= kFirstExitRing) {
        const F32 least = partial0 < partial1 ? partial0 : partial1;  // one comparison with the bound for L lanes
        if (!simd::any(least < bound)) return false;
      }
    }
  }
  std::memcpy(out.cost.data(), &partial0, sizeof partial0);
  std::memcpy(out.cost.data() + half, &partial1, sizeof partial1);
  return true;
}

using Stage1 = bool (*)(const KernelInput&, int, int, float, const float*, LaneStats&);

TMTRACK_SIMD_CLONES bool stage1_narrow16(const KernelInput& in, int y, int x0, float bound, const float* init,
                                         LaneStats& out) {
  return stage1_body<Lanes<16>, false>(in, y, x0, bound, init, out);
}

TMTRACK_SIMD_CLONES bool stage1_wide16(const KernelInput& in, int y, int x0, float bound, const float* init,
                                       LaneStats& out) {
  return stage1_body<Lanes<16>, true>(in, y, x0, bound, init, out);
}

/// The stage-1 kernel for the ring size, and how many positions it handles per call.
void pick_stage1(bool wide, Stage1& kernel, int& lanes) {
  kernel = wide ? stage1_wide16 : stage1_narrow16;
  lanes = 16;
}

/// Stage 2 for one position (region offset `at`): the dipole part Σ_c W_c Σ_k w_k |â_k − â_k(template)|, with
/// â_k = |Σ_{j∈k} v_j e^{iφ_j}| · (1/N_k) · inv_c. The first harmonic of a centre-symmetric ring ignores the mean
/// (Σ e^{iφ} = 0 over the ring), so raw values do. Stops as soon as the sum reaches `budget` (the position cannot
/// win any more) and then returns a value ≥ `budget`.
TMTRACK_SIMD_CLONES float dipole_cost(const KernelInput& in, std::ptrdiff_t at, float inv_grey, float inv_gradient,
                                      float budget) {
  const std::array<float, 2> inv = {inv_grey, inv_gradient};
  float total = 0.0f;
  for (std::size_t c = 0; c < 2; ++c) {
    const std::uint16_t* base = in.value[c] + at;
    for (int k = 0; k < in.rings; ++k) {
      const int begin = in.dipole_begin[k], end = in.dipole_begin[k + 1];
      F32V re = {}, im = {};
      for (int j = begin; j < end; j += 8) {
        // Built in registers: scalar stores reloaded as one vector would stall on store forwarding.
        const std::int32_t* o = in.dipole_offsets + j;
        const I32V p = {base[o[0]], base[o[1]], base[o[2]], base[o[3]], base[o[4]], base[o[5]], base[o[6]], base[o[7]]};
        const F32V v = __builtin_convertvector(p, F32V);
        F32V cs, sn;
        simd::load(cs, in.dipole_cosine + j);
        simd::load(sn, in.dipole_sine + j);
        re += v * cs;
        im += v * sn;
      }
      float sr = 0.0f, si = 0.0f;
      for (int l = 0; l < 8; ++l) {
        sr += re[l];
        si += im[l];
      }
      const float a = std::sqrt(sr * sr + si * si) * in.inv_count[k] * inv[c];
      total += in.weight[c][k] * std::abs(a - in.template_dipole[c][k]);
      if (total >= budget) return total;
    }
  }
  return total;
}

/// A candidate position (region coordinates) and its full cost.
struct Candidate {
  float cost = kInf;
  int x = 0;
  int y = 0;
};

/// A position whose stage-1 cost beat the bound, waiting for stage 2.
struct Deferred {
  float lower = kInf;  // stage-1 cost: a lower bound of the full cost
  int x = 0;
  int y = 0;
  float inv_grey = 0.0f;
  float inv_gradient = 0.0f;
};

/// The K best candidates, pairwise more than `radius` apart (Chebyshev distance): distinct minima, not one basin.
/// A position can enter only with a cost below `bound()`, so a lower bound ≥ `bound()` safely excludes it.
class CandidateList {
 public:
  CandidateList(int capacity, int radius) : capacity_(capacity), radius_(radius) {}

  [[nodiscard]] float bound() const {
    return static_cast<int>(items_.size()) < capacity_ ? kInf : items_.back().cost;
  }
  void offer(const Candidate& c) {
    if (!(c.cost < bound())) return;
    const auto near = [&](const Candidate& o) {
      return std::max(std::abs(o.x - c.x), std::abs(o.y - c.y)) <= radius_;
    };
    for (const Candidate& o : items_) {
      if (near(o) && o.cost <= c.cost) return;
    }
    std::erase_if(items_, near);
    items_.insert(std::upper_bound(items_.begin(), items_.end(), c,
                                   [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; }),
                  c);
    if (static_cast<int>(items_.size()) > capacity_) items_.pop_back();
  }
  [[nodiscard]] const std::vector<Candidate>& items() const { return items_; }

 private:
  int capacity_;
  int radius_;
  std::vector<Candidate> items_;
};

/// Adds to `v` itself with every lane moved K lanes up (zeros coming in at the bottom).
template <int K, class V>
[[gnu::always_inline]] inline void add_shifted_up(V& v) {
  constexpr int n = sizeof(V) / sizeof(v[0]);
  [&]<int... I>(std::integer_sequence<int, I...>) [[gnu::always_inline]] {
    v += __builtin_shufflevector(v, V{}, (I >= K ? I - K : n)...);
  }(std::make_integer_sequence<int, n>{});
}

/// `v` replaced by the inclusive prefix sums of its lanes plus `carry` (every lane the sum before the vector): a
/// log-step scan, the same integers as a running sum (unsigned arithmetic wraps the same either way).
template <class V>
[[gnu::always_inline]] inline void scan_lanes(V& v, const V& carry) {
  constexpr int n = sizeof(V) / sizeof(v[0]);
  add_shifted_up<1>(v);
  add_shifted_up<2>(v);
  add_shifted_up<4>(v);
  if constexpr (n > 8) add_shifted_up<8>(v);
  v += carry;
}

/// A row's three running sums (see RingMatcher::Impl::prepare) over its first `count` values: out[x + 1] is the sum
/// of values 0..x. Sixteen values at a time (the scalar loop's three stores a value were most of `prepare`).
TMTRACK_SIMD_CLONES void prefix_row(const std::uint16_t* grey, const std::uint16_t* gradient, int count,
                                    std::uint16_t* grey_sum, std::uint16_t* gradient_sum, std::uint32_t* grey_sq) {
  using U16 = Lanes<16>::U16;
  using U32 = Lanes<16>::U32;
  using U16Half = Lanes<16>::U16Half;
  U16 s0 = {}, s1 = {};  // every lane the sum so far
  U32 q = {};
  grey_sum[0] = gradient_sum[0] = 0;
  grey_sq[0] = 0;
  int x = 0;
  for (; x + 16 <= count; x += 16) {
    U16 g, a, b;
    simd::load(g, grey + x);
    simd::load(b, gradient + x);
    a = g;
    scan_lanes(a, s0);
    scan_lanes(b, s1);
    U16Half lo, hi;
    simd::split(g, lo, hi);
    const U32 wide_lo = __builtin_convertvector(lo, U32), wide_hi = __builtin_convertvector(hi, U32);
    U32 qa = wide_lo * wide_lo, qb = wide_hi * wide_hi;
    scan_lanes(qa, q);
    scan_lanes(qb, U32{} + qa[7]);
    std::memcpy(grey_sum + x + 1, &a, sizeof a);
    std::memcpy(gradient_sum + x + 1, &b, sizeof b);
    std::memcpy(grey_sq + x + 1, &qa, sizeof qa);
    std::memcpy(grey_sq + x + 9, &qb, sizeof qb);
    s0 = U16{} + a[15];
    s1 = U16{} + b[15];
    q = U32{} + qb[7];
  }
  std::uint16_t t0 = s0[0], t1 = s1[0];
  std::uint32_t tq = q[0];
  for (; x < count; ++x) {
    t0 = static_cast<std::uint16_t>(t0 + grey[x]);
    t1 = static_cast<std::uint16_t>(t1 + gradient[x]);
    tq += static_cast<std::uint32_t>(grey[x]) * grey[x];
    grey_sum[x + 1] = t0;
    gradient_sum[x + 1] = t1;
    grey_sq[x + 1] = tq;
  }
}

}  // namespace

cv::Mat patch_with_margin(const cv::Mat& grey, cv::Point top_left, int size) {
  check_image(grey, "patch_with_margin");
  const cv::Rect square(top_left, cv::Size(size, size));
  if (size < 1 || (square & cv::Rect(0, 0, grey.cols, grey.rows)) != square) {
    throw Error("patch_with_margin: the " + std::to_string(size) + "x" + std::to_string(size) + " square at (" +
                std::to_string(top_left.x) + "," + std::to_string(top_left.y) + ") is not inside the " +
                std::to_string(grey.cols) + "x" + std::to_string(grey.rows) + " image");
  }
  cv::Mat out(size + 2, size + 2, CV_32FC1);
  for (int r = 0; r < size + 2; ++r) {
    const int row = std::clamp(top_left.y - 1 + r, 0, grey.rows - 1);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < size + 2; ++c) {
      const int col = std::clamp(top_left.x - 1 + c, 0, grey.cols - 1);
      o[c] = grey.depth() == CV_8U ? static_cast<float>(grey.at<std::uint8_t>(row, col)) : grey.at<float>(row, col);
    }
  }
  return out;
}

struct RingMatcher::Impl {
  Impl(int size, const RingCriterionParams& p);

  RingLayout layout;
  RingCriterionParams params;
  Stage1 stage1 = nullptr;  // the stage-1 kernel for this CPU and ring size
  int lanes_per_call = 16;
  std::vector<std::int32_t> ring_begin;
  std::vector<float> inv_count;
  std::array<std::vector<float>, 2> weight;
  std::vector<std::int32_t> dipole_begin;        // padded rings, see KernelInput
  std::vector<std::int32_t> dipole_pixel;        // disc pixel (ring order) per padded slot, −1 for padding
  std::vector<float> dipole_cosine, dipole_sine;

  // The template.
  bool has_template = false;
  RingProfile profile;
  std::array<std::vector<float>, 2> template_mean, template_dipole;  // per ring
  std::array<std::vector<float>, 2> template_pixels;                 // per disc pixel (pixel-wise NSAD)
  std::array<std::vector<float>, 2> template_ring_mean;              // raw ring means (pixel-wise NSAD)
  std::array<std::vector<std::complex<double>>, 2> template_harmonic;  // normalised first harmonics
  std::vector<std::complex<double>> unit;  // e^{iφ_j} per disc pixel, ring order (0 at the centre)
  std::vector<double> unit_x, unit_y;      // its real and imaginary parts (describe's vectorised sums)

  /// One channel's per-ring statistics from its values in ring order.
  struct ChannelStats {
    std::vector<double> mean, dipole, ring_mean;
    std::vector<std::complex<double>> harmonic;  // Σ v_j e^{iφ_j} / (N_k · scale)
  };
  /// Grey values and gradient levels of the disc pixels of an (N+2)×(N+2) patch, in ring order.
  [[nodiscard]] std::array<std::vector<double>, 2> sample(const cv::Mat& patch) const;
  [[nodiscard]] ChannelStats describe(const std::vector<double>& values, RingNormalisation normalisation) const;

  // The region of the current search; position (x, y) of the region is frame position origin + (x, y).
  std::ptrdiff_t stride = 0, prefix_stride = 0;
  std::array<std::vector<std::uint16_t>, 2> value;
  std::array<std::vector<std::uint16_t>, 2> sum;
  std::vector<std::uint32_t> sum_sq;
  int group_rows = 1;
  std::vector<std::int32_t> offsets, dipole_offsets;
  std::ptrdiff_t offsets_stride = -1;  // the row stride offsets, dipole_offsets, disc and nested were computed for
  std::vector<DiscRun> disc;
  std::vector<DiscRun> nested;  // see KernelInput::nested
  std::vector<std::int32_t> nested_begin;
  std::vector<DiscRun> nested_rows;  // the same with `row` a layout row (prepare scales it by the prefix stride)
  std::vector<Deferred> deferred;

  void set_template(const cv::Mat& patch);
  void prepare(const cv::Mat& grey, const cv::Rect& valid);
  [[nodiscard]] KernelInput kernel_input();
  float evaluate(int x, int y, float bound);
  /// Full costs of positions (x0 + lane, y) for the given lanes (< kMaxLanes), written to `out` in order.
  void costs_at(int x0, int y, std::initializer_list<int> lanes, float* out);
  float pixel_nsad(int x, int y, float bound);
  /// The rotation (degrees, NaN without phase) for region position (x, y) of the prepared buffers: see
  /// rotation_at.
  double rotation(int x, int y);
  void scan(const cv::Rect& rect, int step, cv::Point start, CandidateList& list, int& visited, int& evaluated);
};

RingMatcher::Impl::Impl(int size, const RingCriterionParams& p) : layout(size), params(p) {
  params.validate();
  const int rings = layout.ring_count();
  const double centre = (size - 1) / 2.0;
  const std::vector<double> w = ring_weights(layout, params.ring_weights);
  ring_begin.push_back(0);
  dipole_begin.push_back(0);
  int max_ring = 0;
  const auto pixels = layout.pixels();
  for (int k = 0; k < rings; ++k) {
    const int count = layout.ring_pixel_count(k);
    max_ring = std::max(max_ring, count);
    ring_begin.push_back(ring_begin.back() + count);
    inv_count.push_back(static_cast<float>(1.0 / count));
    weight[0].push_back(static_cast<float>(params.grey_weight * w[static_cast<std::size_t>(k)]));
    weight[1].push_back(static_cast<float>(params.gradient_weight * w[static_cast<std::size_t>(k)]));
    for (int j = ring_begin[static_cast<std::size_t>(k)]; j < ring_begin[static_cast<std::size_t>(k) + 1]; ++j) {
      const cv::Point px = pixels[static_cast<std::size_t>(j)];
      const double dx = px.x - centre, dy = px.y - centre;
      const double d = std::hypot(dx, dy);
      dipole_pixel.push_back(j);
      unit.emplace_back(d > 0.0 ? dx / d : 0.0, d > 0.0 ? dy / d : 0.0);
      unit_x.push_back(unit.back().real());
      unit_y.push_back(unit.back().imag());
      dipole_cosine.push_back(d > 0.0 ? static_cast<float>(dx / d) : 0.0f);
      dipole_sine.push_back(d > 0.0 ? static_cast<float>(dy / d) : 0.0f);
    }
    while (dipole_pixel.size() % 8 != 0) {
      dipole_pixel.push_back(-1);
      dipole_cosine.push_back(0.0f);
      dipole_sine.push_back(0.0f);
    }
    dipole_begin.push_back(static_cast<std::int32_t>(dipole_pixel.size()));
  }
  const bool wide = max_ring * 255 > 65535;
  pick_stage1(wide, stage1, lanes_per_call);
  // The narrow kernel's disc rows per ring (see KernelInput::nested): the disc of rings 0..k is row-convex (a
  // digital disc), a run per row; it is used where its two reads a row are fewer than the ring's pixels.
  nested_begin.push_back(0);
  for (int k = 0; k < rings; ++k) {
    std::vector<DiscRun> runs;
    bool convex = !wide;
    for (int y = 0; y < size && convex; ++y) {
      int first = -1, end = -1;
      for (int x = 0; x < size; ++x) {
        const int r = layout.ring_of(x, y);
        if (r < 0 || r > k) continue;
        if (first < 0) first = x;
        convex = convex && (end < 0 || end == x);  // contiguous
        end = x + 1;
      }
      if (first >= 0) runs.push_back({y, first, end});
    }
    if (convex && 2 * static_cast<int>(runs.size()) < layout.ring_pixel_count(k)) {
      nested_rows.insert(nested_rows.end(), runs.begin(), runs.end());
    }
    nested_begin.push_back(static_cast<std::int32_t>(nested_rows.size()));
  }
}

std::array<std::vector<double>, 2> RingMatcher::Impl::sample(const cv::Mat& patch) const {
  const int n = layout.size();
  thread_local cv::Mat levels;  // scratch: a template is set every tracking frame
  levels.create(n, n, CV_16UC1);
  detail::gradient_levels(patch, cv::Rect(1, 1, n, n), params.gradient, levels.ptr<std::uint16_t>(0),
                          static_cast<std::ptrdiff_t>(levels.step1()));
  const auto pixels = layout.pixels();
  std::array<std::vector<double>, 2> values;
  values[0].reserve(pixels.size());
  values[1].reserve(pixels.size());
  const bool floats = patch.depth() == CV_32F;
  for (const cv::Point& p : pixels) {
    values[0].push_back(floats ? static_cast<double>(patch.at<float>(p.y + 1, p.x + 1))
                               : static_cast<double>(patch.at<std::uint8_t>(p.y + 1, p.x + 1)));
    values[1].push_back(levels.at<std::uint16_t>(p.y, p.x));
  }
  return values;
}

RingMatcher::Impl::ChannelStats RingMatcher::Impl::describe(const std::vector<double>& v,
                                                            RingNormalisation normalisation) const {
  // The same statistics as ring_channel_profile, from the precomputed unit vectors (no trigonometry here).
  const int rings = layout.ring_count();
  ChannelStats out;
  // Four partial sums each (one running sum is a chain of dependent additions).
  std::array<double, 4> part{}, part_sq{};
  std::size_t i = 0;
  for (; i + 4 <= v.size(); i += 4) {
    for (std::size_t k = 0; k < 4; ++k) {
      part[k] += v[i + k];
      part_sq[k] += v[i + k] * v[i + k];
    }
  }
  for (; i < v.size(); ++i) {
    part[0] += v[i];
    part_sq[0] += v[i] * v[i];
  }
  const double total = (part[0] + part[1]) + (part[2] + part[3]);
  const double total_sq = (part_sq[0] + part_sq[1]) + (part_sq[2] + part_sq[3]);
  const double count = layout.disc_pixel_count();
  const double mean = total / count;
  const double spread = normalisation == RingNormalisation::standardised
                            ? std::sqrt(std::max(total_sq / count - mean * mean, 0.0))
                            : mean;
  const double scale = std::max(spread, kRingMinContrast);
  for (int k = 0; k < rings; ++k) {
    // Four partial sums of each, four pixels at a time (one running sum is a chain of dependent additions).
    std::array<double, 4> ring_sum{}, re{}, im{};
    const auto begin = static_cast<std::size_t>(ring_begin[static_cast<std::size_t>(k)]);
    const auto end = static_cast<std::size_t>(ring_begin[static_cast<std::size_t>(k) + 1]);
    std::size_t j = begin;
    for (; j + 4 <= end; j += 4) {
      for (std::size_t h = 0; h < 4; ++h) {
        const double x = v[j + h];
        ring_sum[h] += x;
        re[h] += x * unit_x[j + h];
        im[h] += x * unit_y[j + h];
      }
    }
    for (; j < end; ++j) {
      ring_sum[0] += v[j];
      re[0] += v[j] * unit_x[j];
      im[0] += v[j] * unit_y[j];
    }
    const auto total4 = [](const std::array<double, 4>& a) { return (a[0] + a[1]) + (a[2] + a[3]); };
    const double sum_k = total4(ring_sum);
    const std::complex<double> harmonic(total4(re), total4(im));
    const double nk = layout.ring_pixel_count(k);
    out.ring_mean.push_back(sum_k / nk);
    out.mean.push_back((sum_k / nk - mean) / scale);
    out.harmonic.push_back(harmonic / (nk * scale));
    out.dipole.push_back(std::sqrt(std::norm(out.harmonic.back())));  // |·| without the slow hypot
  }
  return out;
}

void RingMatcher::Impl::set_template(const cv::Mat& patch) {
  const int n = layout.size();
  check_image(patch, "RingMatcher::set_template");
  if (patch.cols != n + 2 || patch.rows != n + 2) {
    throw Error("RingMatcher::set_template: expected a " + std::to_string(n + 2) + "x" + std::to_string(n + 2) +
                " patch (the " + std::to_string(n) + "x" + std::to_string(n) +
                " template with a one-pixel margin), got " + std::to_string(patch.cols) + "x" +
                std::to_string(patch.rows));
  }
  const auto values = sample(patch);
  const std::array<RingNormalisation, 2> norms = {RingNormalisation::standardised, RingNormalisation::relative};
  const std::array<RingChannelProfile*, 2> channels = {&profile.grey, &profile.gradient};
  for (std::size_t c = 0; c < 2; ++c) {
    const ChannelStats st = describe(values[c], norms[c]);
    channels[c]->mean = st.mean;
    channels[c]->dipole = st.dipole;
    template_mean[c].assign(st.mean.begin(), st.mean.end());
    template_dipole[c].assign(st.dipole.begin(), st.dipole.end());
    template_ring_mean[c].assign(st.ring_mean.begin(), st.ring_mean.end());
    template_pixels[c].assign(values[c].begin(), values[c].end());
    template_harmonic[c] = st.harmonic;
  }
  has_template = true;
}

void RingMatcher::Impl::prepare(const cv::Mat& grey, const cv::Rect& valid) {
  const int n = layout.size();
  const int padded = (valid.width + kMaxLanes - 1) / kMaxLanes * kMaxLanes;
  const int width = padded + kMaxLanes + n;  // room for a block of lanes starting at any position of the rectangle
  const int height = valid.height + n - 1;
  stride = width;
  prefix_stride = width + 1;
  // Columns the valid positions read; the rest of each row is lane padding (zeros, read only by ignored lanes).
  const int frame_cols = std::min(valid.width + n - 1, grey.cols - valid.x);
  const auto cells = static_cast<std::size_t>(stride) * height;
  const auto prefix_cells = static_cast<std::size_t>(prefix_stride) * height;
  for (std::size_t c = 0; c < 2; ++c) {
    value[c].resize(cells + 2);  // +2: room for the 32-bit reads of the last 16-bit value
    sum[c].resize(prefix_cells);
  }
  sum_sq.resize(prefix_cells);
  for (int r = 0; r < height; ++r) {
    std::uint16_t* dst = value[0].data() + r * stride;
    if (grey.depth() == CV_8U) {
      const std::uint8_t* src = grey.ptr<std::uint8_t>(valid.y + r) + valid.x;
      for (int x = 0; x < frame_cols; ++x) dst[x] = src[x];
    } else {
      const float* src = grey.ptr<float>(valid.y + r) + valid.x;
      for (int x = 0; x < frame_cols; ++x) {
        dst[x] = static_cast<std::uint16_t>(std::clamp(std::lround(src[x]), 0L, 255L));
      }
    }
    std::fill(dst + frame_cols, dst + width, std::uint16_t{0});  // beyond the frame (only padding lanes read it)
    std::fill(value[1].data() + r * stride + frame_cols, value[1].data() + (r + 1) * stride, std::uint16_t{0});
  }
  detail::gradient_levels(grey, cv::Rect(valid.x, valid.y, frame_cols, height), params.gradient, value[1].data(),
                          stride);
  for (int r = 0; r < height; ++r) {
    const std::uint16_t* grey_row = value[0].data() + r * stride;
    const std::uint16_t* gradient_row = value[1].data() + r * stride;
    std::uint16_t* grey_sum = sum[0].data() + r * prefix_stride;
    std::uint16_t* gradient_sum = sum[1].data() + r * prefix_stride;
    std::uint32_t* grey_sq = sum_sq.data() + r * prefix_stride;
    // Modulo 2^16 on purpose: any run of fewer than 257 values has a sum below 2^16, which comes out exact.
    prefix_row(grey_row, gradient_row, frame_cols, grey_sum, gradient_sum, grey_sq);
    const std::uint16_t s0 = grey_sum[frame_cols], s1 = gradient_sum[frame_cols];
    const std::uint32_t q = grey_sq[frame_cols];
    std::fill(grey_sum + frame_cols + 1, grey_sum + width + 1, s0);  // the zero padding adds nothing
    std::fill(gradient_sum + frame_cols + 1, gradient_sum + width + 1, s1);
    std::fill(grey_sq + frame_cols + 1, grey_sq + width + 1, q);
  }
  group_rows = std::max(1, 65535 / (255 * n));
  if (offsets_stride == stride) return;  // the offsets below depend on the buffers' row stride alone
  offsets_stride = stride;
  offsets.clear();
  for (const cv::Point& p : layout.pixels()) offsets.push_back(static_cast<std::int32_t>(p.y * stride + p.x));
  dipole_offsets.clear();
  for (const std::int32_t j : dipole_pixel) dipole_offsets.push_back(j < 0 ? 0 : offsets[static_cast<std::size_t>(j)]);
  disc.clear();
  for (const DiscRow& row : layout.disc_rows()) {
    disc.push_back({static_cast<std::int32_t>(row.row * prefix_stride), row.first_col, row.last_col + 1});
  }
  nested.clear();
  for (const DiscRun& run : nested_rows) {
    nested.push_back({static_cast<std::int32_t>(run.row * prefix_stride), run.first, run.end});
  }
}

KernelInput RingMatcher::Impl::kernel_input() {
  KernelInput in;
  for (std::size_t c = 0; c < 2; ++c) {
    in.value[c] = value[c].data();
    in.sum[c] = sum[c].data();
    in.weight[c] = weight[c].data();
    in.template_mean[c] = template_mean[c].data();
    in.template_dipole[c] = template_dipole[c].data();
  }
  in.sum_sq = sum_sq.data();
  in.stride = stride;
  in.prefix_stride = prefix_stride;
  in.group_rows = group_rows;
  in.offsets = offsets.data();
  in.ring_begin = ring_begin.data();
  in.rings = layout.ring_count();
  in.inv_count = inv_count.data();
  in.disc = disc.data();
  in.disc_rows = static_cast<int>(disc.size());
  in.disc_pixels = layout.disc_pixel_count();
  in.nested = nested.data();
  in.nested_begin = nested_begin.data();
  in.dipole_offsets = dipole_offsets.data();
  in.dipole_begin = dipole_begin.data();
  in.dipole_cosine = dipole_cosine.data();
  in.dipole_sine = dipole_sine.data();
  return in;
}

float RingMatcher::Impl::evaluate(int x, int y, float bound) {
  if (params.criterion == RingCriterion::ring_pixel_nsad) return pixel_nsad(x, y, bound);
  float cost = 0.0f;
  costs_at(x, y, {0}, &cost);
  return cost;
}

void RingMatcher::Impl::costs_at(int x0, int y, std::initializer_list<int> lanes, float* out) {
  if (params.criterion == RingCriterion::ring_pixel_nsad) {
    for (const int l : lanes) *out++ = pixel_nsad(x0 + l, y, kInf);
    return;
  }
  // The positions x0 + lane of row y through the same kernels as the search, so both give identical costs.
  const KernelInput in = kernel_input();
  alignas(64) std::array<float, kMaxLanes> init;
  init.fill(kInf);
  for (const int l : lanes) init[static_cast<std::size_t>(l)] = 0.0f;
  LaneStats stats;
  stage1(in, y, x0, kInf, init.data(), stats);
  for (const int l : lanes) {
    const auto i = static_cast<std::size_t>(l);
    float cost = stats.cost[i];
    if (params.ring_dipole) {
      cost += dipole_cost(in, y * stride + x0 + l, stats.inv_contrast[0][i], stats.inv_contrast[1][i], kInf);
    }
    *out++ = cost;
  }
}

float RingMatcher::Impl::pixel_nsad(int x, int y, float bound) {
  // Eq. (6) on both channels, averaged over the disc pixels: (W1·Σ_grey + W2·Σ_gradient) / N_disc.
  const float scale = 1.0f / static_cast<float>(layout.disc_pixel_count());
  const std::array<float, 2> channel_weight = {static_cast<float>(params.grey_weight) * scale,
                                               static_cast<float>(params.gradient_weight) * scale};
  const auto denominator_floor = static_cast<float>(kNsadMinDenominator);
  float cost = 0.0f;
  for (int k = 0; k < layout.ring_count(); ++k) {
    const auto begin = static_cast<std::size_t>(ring_begin[static_cast<std::size_t>(k)]);
    const auto end = static_cast<std::size_t>(ring_begin[static_cast<std::size_t>(k) + 1]);
    for (std::size_t c = 0; c < 2; ++c) {
      const std::uint16_t* base = value[c].data() + y * stride + x;
      std::uint32_t ring = 0;
      for (std::size_t j = begin; j < end; ++j) ring += base[offsets[j]];
      const float mb = static_cast<float>(ring) * inv_count[static_cast<std::size_t>(k)];
      const float ma = template_ring_mean[c][static_cast<std::size_t>(k)];
      float e = 0.0f;
      for (std::size_t j = begin; j < end; ++j) {
        const float a = template_pixels[c][j];
        const auto b = static_cast<float>(base[offsets[j]]);
        e += std::abs((a - ma) - (b - mb)) / std::max({a, b, denominator_floor});
      }
      cost += channel_weight[c] * e;
    }
    if (cost >= bound) return cost;  // early termination: the remaining rings only add
  }
  return cost;
}

double RingMatcher::Impl::rotation(int x, int y) {
  // The channels' disc scales through the search's own stage 1, so both normalise exactly as the criterion does.
  const KernelInput in = kernel_input();
  alignas(64) std::array<float, kMaxLanes> init;
  init.fill(kInf);
  init[0] = 0.0f;
  LaneStats stats;
  stage1(in, y, x, kInf, init.data(), stats);
  std::complex<double> acc;
  double reference = 0.0;  // what |acc| could be if every ring were lopsided: below it by far, no phase at all
  for (std::size_t c = 0; c < 2; ++c) {
    const std::uint16_t* base = value[c].data() + y * stride + x;
    const double inv = stats.inv_contrast[c][0];
    for (std::size_t k = 0; k + 1 < ring_begin.size(); ++k) {
      std::complex<double> harmonic;
      double total = 0.0;
      for (auto j = static_cast<std::size_t>(ring_begin[k]); j < static_cast<std::size_t>(ring_begin[k + 1]); ++j) {
        const auto v = static_cast<double>(base[offsets[j]]);
        harmonic += v * unit[j];
        total += v;
      }
      // weight = W_c·w_k; candidate F_k = Σ v_j e^{iφ_j} / (N_k · scale), as the template's.
      const double factor = static_cast<double>(weight[c][k]) * static_cast<double>(inv_count[k]) * inv;
      const std::complex<double> term = factor * harmonic * std::conj(template_harmonic[c][k]);
      acc += term;
      reference += factor * total * std::sqrt(std::norm(template_harmonic[c][k]));
    }
  }
  // A flat patch (or one symmetric about its centre) leaves only rounding: |acc| ~ 1e-16 · reference.
  if (!(std::abs(acc) > 1e-9 * reference)) return std::numeric_limits<double>::quiet_NaN();
  return -std::arg(acc) * 180.0 / std::acos(-1.0);
}

void RingMatcher::Impl::scan(const cv::Rect& rect, int step, cv::Point start, CandidateList& list, int& visited,
                             int& evaluated) {
  if (params.criterion == RingCriterion::ring_pixel_nsad) {
    for (int y = rect.y; y < rect.y + rect.height; y += step) {
      for (int x = rect.x; x < rect.x + rect.width; x += step) {
        ++visited;
        ++evaluated;
        list.offer({evaluate(x, y, list.bound()), x, y});
      }
    }
    return;
  }
  const KernelInput in = kernel_input();
  LaneStats stats;
  // Blocks nearest to `start` first (rows by distance, then blocks within a row): when the best position is near
  // it (a good prediction), the bound tightens at once and the early termination discards more of the rest.
  std::vector<int> rows;
  for (int y = rect.y; y < rect.y + rect.height; y += step) rows.push_back(y);
  std::stable_sort(rows.begin(), rows.end(),
                   [&](int a, int b) { return std::abs(a - start.y) < std::abs(b - start.y); });
  // A block's lanes to evaluate (0) or ignore (+∞) are the same on every row, so they are set once, and the
  // kernel reads them long after they were written (a vector load right after scalar stores stalls).
  struct Block {
    int x0 = 0;
    int lanes = 0;
    alignas(64) std::array<float, kMaxLanes> init{};
  };
  std::vector<Block> blocks;
  for (int x0 = rect.x; x0 < rect.x + rect.width; x0 += lanes_per_call) {
    Block& b = blocks.emplace_back();
    b.x0 = x0;
    b.init.fill(kInf);
    for (int l = 0; l < lanes_per_call; ++l) {
      const int x = x0 + l;
      if (x < rect.x + rect.width && (x - rect.x) % step == 0) {
        b.init[static_cast<std::size_t>(l)] = 0.0f;
        ++b.lanes;
      }
    }
  }
  std::erase_if(blocks, [](const Block& b) { return b.lanes == 0; });
  const auto block_distance = [&](const Block& b) {
    return start.x < b.x0 ? b.x0 - start.x
                          : (start.x >= b.x0 + lanes_per_call ? start.x - b.x0 - lanes_per_call + 1 : 0);
  };
  std::stable_sort(blocks.begin(), blocks.end(),
                   [&](const Block& a, const Block& b) { return block_distance(a) < block_distance(b); });
  const auto full_cost = [&](const Deferred& d) {
    ++evaluated;
    const float budget = list.bound() - d.lower;
    const float dipole =
        params.ring_dipole ? dipole_cost(in, d.y * stride + d.x, d.inv_grey, d.inv_gradient, budget) : 0.0f;
    list.offer({d.lower + dipole, d.x, d.y});
  };
  deferred.clear();
  for (const int y : rows) {
    for (const Block& block : blocks) {
      const int x0 = block.x0;
      visited += block.lanes;
      const float bound = list.bound();
      if (!stage1(in, y, x0, bound, block.init.data(), stats)) continue;
      // The lane with the smallest lower bound gets its full cost now (tightening the bound for what follows);
      // the other survivors wait, and most of them fall below the final bound without a stage 2.
      const auto begin = static_cast<std::ptrdiff_t>(deferred.size());
      for (int l = 0; l < lanes_per_call; ++l) {
        const auto i = static_cast<std::size_t>(l);
        if (stats.cost[i] < bound) {
          deferred.push_back({stats.cost[i], x0 + l, y, stats.inv_contrast[0][i], stats.inv_contrast[1][i]});
        }
      }
      if (static_cast<std::ptrdiff_t>(deferred.size()) > begin) {
        const auto best = std::min_element(deferred.begin() + begin, deferred.end(),
                                           [](const Deferred& a, const Deferred& b) { return a.lower < b.lower; });
        const Deferred now = *best;
        deferred.erase(best);
        full_cost(now);
      }
    }
  }
  // Stage 2 for the waiting positions, most promising first, until their lower bound reaches the bound.
  std::sort(deferred.begin(), deferred.end(), [](const Deferred& a, const Deferred& b) { return a.lower < b.lower; });
  for (const Deferred& d : deferred) {
    if (!(d.lower < list.bound())) break;
    full_cost(d);
  }
}

RingMatcher::RingMatcher(int size, const RingCriterionParams& params) : impl_(std::make_unique<Impl>(size, params)) {}
RingMatcher::~RingMatcher() = default;
RingMatcher::RingMatcher(RingMatcher&&) noexcept = default;
RingMatcher& RingMatcher::operator=(RingMatcher&&) noexcept = default;

const RingLayout& RingMatcher::layout() const { return impl_->layout; }
const RingCriterionParams& RingMatcher::params() const { return impl_->params; }
void RingMatcher::set_template(const cv::Mat& patch) { impl_->set_template(patch); }
bool RingMatcher::has_template() const { return impl_->has_template; }
const RingProfile& RingMatcher::template_profile() const {
  if (!impl_->has_template) throw Error("RingMatcher::template_profile: no template set");
  return impl_->profile;
}

double RingMatcher::cost_at(const cv::Mat& grey, cv::Point top_left) {
  if (!impl_->has_template) throw Error("RingMatcher::cost_at: no template set");
  check_image(grey, "RingMatcher::cost_at");
  check_fits(grey, top_left, impl_->layout.size(), "RingMatcher::cost_at");
  impl_->prepare(grey, cv::Rect(top_left, cv::Size(1, 1)));
  return impl_->evaluate(0, 0, kInf);
}

namespace {
/// The square of `grey` at `top_left` prepared as a one-position search of `impl` (checked first, errors naming
/// `what`): the buffers rotation() reads.
template <typename Impl>
void prepare_square(Impl& impl, const cv::Mat& grey, cv::Point top_left, const std::string& what) {
  if (!impl.has_template) throw Error(what + ": no template set");
  check_image(grey, what.c_str());
  check_fits(grey, top_left, impl.layout.size(), what.c_str());
  impl.prepare(grey, cv::Rect(top_left, cv::Size(1, 1)));
}
}  // namespace

double RingMatcher::rotation_at(const cv::Mat& grey, cv::Point top_left) {
  prepare_square(*impl_, grey, top_left, "RingMatcher::rotation_at");
  return impl_->rotation(0, 0);
}


MatchResult RingMatcher::search(const cv::Mat& grey, const cv::Rect& positions, const SearchOptions& options,
                                std::optional<cv::Point> hint) {
  SearchOptions one = options;
  one.matches = 1;
  std::vector<MatchResult> best = search_minima(grey, positions, one, hint);
  return best.front();
}

std::vector<MatchResult> RingMatcher::search_minima(const cv::Mat& grey, const cv::Rect& positions,
                                                    const SearchOptions& options, std::optional<cv::Point> hint) {
  Impl& m = *impl_;
  if (!m.has_template) throw Error("RingMatcher::search: no template set");
  check_image(grey, "RingMatcher::search");
  options.validate();
  MatchResult counts;  // positions and evaluated, shared by every result
  const int n = m.layout.size();
  const cv::Rect valid = positions & cv::Rect(0, 0, grey.cols - n + 1, grey.rows - n + 1);
  if (valid.width <= 0 || valid.height <= 0) return {counts};
  m.prepare(grey, valid);
  const cv::Rect all(0, 0, valid.width, valid.height);

  // Without a hint the scan starts at the centre (a target is more often there than in a corner).
  const cv::Point start = hint ? *hint - valid.tl() : cv::Point(valid.width / 2, valid.height / 2);
  // Distinct minima: pairwise more than N/2 apart (one result is simply the minimum).
  CandidateList best(options.matches, options.matches > 1 ? n / 2 : 0);
  if (options.strategy == SearchStrategy::exhaustive) {
    m.scan(all, 1, start, best, counts.positions, counts.evaluated);
  } else {
    const int step = options.coarse_step > 0 ? options.coarse_step : automatic_coarse_step(n);
    CandidateList coarse(std::max(options.coarse_candidates, options.matches), step);
    m.scan(all, step, start, coarse, counts.positions, counts.evaluated);
    const int reach = options.fine_square == FineSquare::two_steps ? step : step / 2;
    for (const Candidate& c : coarse.items()) {  // best first, so the fine bound tightens early
      best.offer(c);
      const cv::Rect square = cv::Rect(c.x - reach, c.y - reach, 2 * reach + 1, 2 * reach + 1) & all;
      m.scan(square, 1, {c.x, c.y}, best, counts.positions, counts.evaluated);
    }
  }
  if (best.items().empty()) return {counts};
  std::vector<MatchResult> results;
  for (const Candidate& winner : best.items()) {
    MatchResult result = counts;
    result.found = true;
    result.top_left = valid.tl() + cv::Point(winner.x, winner.y);
    result.cost = winner.cost;
    if (options.rotation) result.rotation = m.rotation(winner.x, winner.y);
    double dx = 0.0, dy = 0.0;
    if (options.subpixel) {
      const bool horizontal = winner.x > 0 && winner.x + 1 < valid.width;
      const bool vertical = winner.y > 0 && winner.y + 1 < valid.height;
      std::array<float, 4> around{};  // x−1, x+1, y−1, y+1
      if (horizontal) m.costs_at(winner.x - 1, winner.y, {0, 2}, around.data());
      if (vertical) {
        m.costs_at(winner.x, winner.y - 1, {0}, around.data() + 2);
        m.costs_at(winner.x, winner.y + 1, {0}, around.data() + 3);
      }
      if (horizontal) dx = parabola_offset(around[0], winner.cost, around[1]);
      if (vertical) dy = parabola_offset(around[2], winner.cost, around[3]);
    }
    result.centre = {result.top_left.x + n / 2.0 + dx, result.top_left.y + n / 2.0 + dy};
    results.push_back(result);
  }
  return results;
}

}  // namespace tmtrack
