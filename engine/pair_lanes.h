// The lane types the pair passes are written with (engine/sph_pairs.inl, engine/dfsph_pairs.inl):
// a pair body is written once for a type `Lanes` holding `Lanes::width` pairs, and compiled once
// per instruction set, as Box2D compiles its contact_solver_wide.inl per width:
//   Lanes2  two pairs per instruction, SSE2: baseline x86-64;
//   Lanes4  four pairs per instruction, AVX2 (chosen at run time, pair_code() in engine/sph.h).
// Both give the same bits: every pair sum is split into kLanes partial sums, entry e of a list
// into partial e % kLanes, each added in list order, and the partials added in one fixed order
// (sum_lanes). Lanes2 keeps two vectors per sum, Lanes4 one. The operations are IEEE
// double operations on each lane, the same for both (no build fuses multiply-adds,
// -ffp-contract=off), so the vector width only sets the speed.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include <immintrin.h>

namespace droplet {

// Partial sums of each pair sum; a pair group is kLanes entries of a list.
inline constexpr std::size_t kLanes = 4;

inline double sum_lanes(const double (&lane)[kLanes]) {
  return (lane[0] + lane[1]) + (lane[2] + lane[3]);
}

// Two pairs per instruction, SSE2 (in every x86-64 CPU, so without a target attribute).
struct Lanes2 {
  static constexpr std::size_t width = 2;
  __m128d v;

  static Lanes2 all(double x) { return {_mm_set1_pd(x)}; }
  static Lanes2 load(const double* a) { return {_mm_loadu_pd(a)}; }
  static Lanes2 gather(const double* a, const std::uint32_t* j) {
    return {_mm_setr_pd(a[j[0]], a[j[1]])};
  }
  // x, y, z of Vec3s j[0..1] of a Vec3 array seen as doubles.
  static void gather3(const double* xyz, const std::uint32_t* j, Lanes2& x, Lanes2& y, Lanes2& z) {
    const double* a = xyz + 3 * std::size_t{j[0]};
    const double* b = xyz + 3 * std::size_t{j[1]};
    const __m128d a_xy = _mm_loadu_pd(a), b_xy = _mm_loadu_pd(b);
    x = {_mm_unpacklo_pd(a_xy, b_xy)}, y = {_mm_unpackhi_pd(a_xy, b_xy)};
    z = {_mm_setr_pd(a[2], b[2])};
  }
  void store(double* out) const { _mm_storeu_pd(out, v); }
  // Floats widened (the first `count` of them, zeros after) and rounded back (the first
  // `count` written).
  static Lanes2 load_floats(const float* a, std::size_t count) {
    return {_mm_setr_pd(count > 0 ? double{a[0]} : 0.0, count > 1 ? double{a[1]} : 0.0)};
  }
  void store_floats(float* out, std::size_t count) const {
    if (count > 0) out[0] = static_cast<float>(_mm_cvtsd_f64(v));
    if (count > 1) out[1] = static_cast<float>(_mm_cvtsd_f64(_mm_unpackhi_pd(v, v)));
  }
  // A pair sum held as kLanes partials, two a vector, added as sum_lanes adds them.
  static double sum(const Lanes2 (&partial)[kLanes / width]) {
    double lane[kLanes];
    partial[0].store(lane), partial[1].store(lane + width);
    return sum_lanes(lane);
  }

  friend Lanes2 operator+(Lanes2 a, Lanes2 b) { return {_mm_add_pd(a.v, b.v)}; }
  friend Lanes2 operator-(Lanes2 a, Lanes2 b) { return {_mm_sub_pd(a.v, b.v)}; }
  friend Lanes2 operator*(Lanes2 a, Lanes2 b) { return {_mm_mul_pd(a.v, b.v)}; }
  friend Lanes2 operator/(Lanes2 a, Lanes2 b) { return {_mm_div_pd(a.v, b.v)}; }
  friend Lanes2 sqrt(Lanes2 a) { return {_mm_sqrt_pd(a.v)}; }
  // maxpd and minpd: a where a > b (a < b), else b.
  friend Lanes2 max(Lanes2 a, Lanes2 b) { return {_mm_max_pd(a.v, b.v)}; }
  friend Lanes2 min(Lanes2 a, Lanes2 b) { return {_mm_min_pd(a.v, b.v)}; }
  // a where a > 0, else b (a bitwise select: SSE2 has no blend).
  friend Lanes2 positive_or(Lanes2 a, Lanes2 b) {
    const __m128d positive = _mm_cmpgt_pd(a.v, _mm_setzero_pd());
    return {_mm_or_pd(_mm_and_pd(positive, a.v), _mm_andnot_pd(positive, b.v))};
  }
};

#define DROPLET_AVX2 gnu::target("avx2"), gnu::always_inline

struct Lanes4 {
  static constexpr std::size_t width = 4;
  __m256d v;

  [[DROPLET_AVX2]] static inline Lanes4 all(double x) { return {_mm256_set1_pd(x)}; }
  [[DROPLET_AVX2]] static inline Lanes4 load(const double* a) { return {_mm256_loadu_pd(a)}; }
  [[DROPLET_AVX2]] static inline Lanes4 gather(const double* a, const std::uint32_t* j) {
    return {_mm256_setr_pd(a[j[0]], a[j[1]], a[j[2]], a[j[3]])};
  }
  // x, y, z of Vec3s j[0..3]: four masked loads (the double after a Vec3 is not read) and a
  // transpose, where one load a coordinate would take twelve.
  [[DROPLET_AVX2]] static inline void gather3(const double* xyz, const std::uint32_t* j, Lanes4& x,
                                              Lanes4& y, Lanes4& z) {
    const __m256i first_three = _mm256_setr_epi64x(-1, -1, -1, 0);
    const __m256d a = _mm256_maskload_pd(xyz + 3 * std::size_t{j[0]}, first_three);
    const __m256d b = _mm256_maskload_pd(xyz + 3 * std::size_t{j[1]}, first_three);
    const __m256d c = _mm256_maskload_pd(xyz + 3 * std::size_t{j[2]}, first_three);
    const __m256d d = _mm256_maskload_pd(xyz + 3 * std::size_t{j[3]}, first_three);
    const __m256d ab_even = _mm256_unpacklo_pd(a, b),
                  ab_odd = _mm256_unpackhi_pd(a, b);  // x x z z, y y 0 0
    const __m256d cd_even = _mm256_unpacklo_pd(c, d), cd_odd = _mm256_unpackhi_pd(c, d);
    x = {_mm256_permute2f128_pd(ab_even, cd_even, 0x20)};
    y = {_mm256_permute2f128_pd(ab_odd, cd_odd, 0x20)};
    z = {_mm256_permute2f128_pd(ab_even, cd_even, 0x31)};
  }
  [[DROPLET_AVX2]] inline void store(double* out) const { _mm256_storeu_pd(out, v); }
  [[DROPLET_AVX2]] static inline Lanes4 load_floats(const float* a, std::size_t count) {
    if (count >= 4) return {_mm256_cvtps_pd(_mm_loadu_ps(a))};
    float part[4] = {};
    for (std::size_t l = 0; l < count; ++l) part[l] = a[l];
    return {_mm256_cvtps_pd(_mm_loadu_ps(part))};
  }
  [[DROPLET_AVX2]] inline void store_floats(float* out, std::size_t count) const {
    if (count >= 4) return _mm_storeu_ps(out, _mm256_cvtpd_ps(v));
    float part[4];
    _mm_storeu_ps(part, _mm256_cvtpd_ps(v));
    for (std::size_t l = 0; l < count; ++l) out[l] = part[l];
  }
  [[DROPLET_AVX2]] static inline double sum(const Lanes4 (&partial)[1]) {
    double lane[kLanes];
    partial[0].store(lane);
    return sum_lanes(lane);
  }

  [[DROPLET_AVX2]] friend inline Lanes4 operator+(Lanes4 a, Lanes4 b) {
    return {_mm256_add_pd(a.v, b.v)};
  }
  [[DROPLET_AVX2]] friend inline Lanes4 operator-(Lanes4 a, Lanes4 b) {
    return {_mm256_sub_pd(a.v, b.v)};
  }
  [[DROPLET_AVX2]] friend inline Lanes4 operator*(Lanes4 a, Lanes4 b) {
    return {_mm256_mul_pd(a.v, b.v)};
  }
  [[DROPLET_AVX2]] friend inline Lanes4 operator/(Lanes4 a, Lanes4 b) {
    return {_mm256_div_pd(a.v, b.v)};
  }
  [[DROPLET_AVX2]] friend inline Lanes4 sqrt(Lanes4 a) { return {_mm256_sqrt_pd(a.v)}; }
  [[DROPLET_AVX2]] friend inline Lanes4 max(Lanes4 a, Lanes4 b) {
    return {_mm256_max_pd(a.v, b.v)};
  }
  [[DROPLET_AVX2]] friend inline Lanes4 min(Lanes4 a, Lanes4 b) {
    return {_mm256_min_pd(a.v, b.v)};
  }
  [[DROPLET_AVX2]] friend inline Lanes4 positive_or(Lanes4 a, Lanes4 b) {
    return {_mm256_blendv_pd(b.v, a.v, _mm256_cmp_pd(a.v, _mm256_setzero_pd(), _CMP_GT_OQ))};
  }
};

#undef DROPLET_AVX2

}  // namespace droplet

// Around the code built for AVX2 (the second inclusion of a pair body): every function defined
// between them, lambdas included, may use AVX2 and inline the Lanes4 operations.
#if defined(__clang__)
#define DROPLET_AVX2_BEGIN \
  _Pragma("clang attribute push(__attribute__((target(\"avx2\"))), apply_to = function)")
#define DROPLET_AVX2_END _Pragma("clang attribute pop")
#else
#define DROPLET_AVX2_BEGIN _Pragma("GCC push_options") _Pragma("GCC target(\"avx2\")")
#define DROPLET_AVX2_END _Pragma("GCC pop_options")
#endif
