#include "engine/analysis/smoothness.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

namespace bead::engine {
namespace {

// Reference values. They were computed outside this code base by a standalone pure-Python 3
// script that follows smoothness.py of github.com/siva82kb/smoothness (spectral_arclength,
// dimensionless_jerk, log_dimensionless_jerk; identical to sparc / dimensionless_jerk2 with
// data_type 'speed' in github.com/siva82kb/SPARC) line by line, with numpy replaced by:
//   nfft = int(2 ** (ceil(log2(N)) + padlevel)); step = fs / nfft;
//   f = [k * step for k in range(ceil(fs / step))]            (np.arange(0, fs, fs / nfft))
//   Mf_k = hypot(fsum(x_n cos), fsum(x_n sin)) of the direct DFT over all nfft bins,
//          sum_n x_n exp(-2 pi i ((n k) mod nfft) / nfft)     (abs(np.fft.fft(x, nfft)))
//   Mf = Mf / max(Mf); sel = [k : f_k <= fc]; inx = [i in sel : Mf_i >= amp_th];
//   band = inx[0]..inx[-1]; SPARC = -sum sqrt((df / (f_last - f_first))^2 + dMf^2);
//   dt = 1 / fs; dur = N * dt; jerk = diff(diff(v)) / dt^2; scale = dur^3 / max|v|^2;
//   DJ = -scale * sum(jerk^2) * dt; LDLJ = -log(abs(DJ)).
// The script reproduces the reference's published doctests (-1.41403, -335.74684, -5.81636).
// It shares no code with smoothness.cpp (which uses a chirp z-transform or Eigen's FFT); the
// vectors below are generated in the script by the same formulas, and the values printed with 17
// significant digits.

// Minimum-jerk speed of a reach of D metres over T seconds starting at t0 (zero outside).
double min_jerk_speed(double t, double t0, double duration, double distance) {
  const double tau = (t - t0) / duration;
  if (tau < 0.0 || tau > 1.0) return 0.0;
  return distance / duration * 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
}

// Python: random.seed(6); [round(random.random(), 4) for _ in range(101)].
constexpr std::array<double, 101> kNoise = {
    0.7933, 0.8220, 0.4850, 0.2616, 0.0005, 0.6628, 0.4703, 0.7597, 0.3732, 0.7701, 0.2727, 0.8019,
    0.7298, 0.4140, 0.5383, 0.6821, 0.1930, 0.5536, 0.8051, 0.2655, 0.8034, 0.6857, 0.8443, 0.3356,
    0.0931, 0.8003, 0.8048, 0.4452, 0.0938, 0.1972, 0.6349, 0.2912, 0.9514, 0.5886, 0.2009, 0.6554,
    0.3604, 0.9327, 0.9095, 0.5147, 0.6446, 0.6979, 0.8055, 0.9764, 0.0284, 0.3614, 0.6017, 0.3043,
    0.5892, 0.0897, 0.8801, 0.5253, 0.1168, 0.6627, 0.3123, 0.1962, 0.4837, 0.1381, 0.2099, 0.8655,
    0.6982, 0.0125, 0.7781, 0.0171, 0.3329, 0.9044, 0.6203, 0.3061, 0.3774, 0.3892, 0.1268, 0.9999,
    0.0538, 0.4229, 0.7463, 0.3978, 0.9810, 0.2453, 0.9793, 0.8923, 0.6702, 0.8895, 0.4472, 0.8313,
    0.7961, 0.5167, 0.4709, 0.7057, 0.4091, 0.0859, 0.7465, 0.2658, 0.4877, 0.7840, 0.1721, 0.0219,
    0.1235, 0.5894, 0.3610, 0.2563, 0.4515};

struct ReferenceCase {
  std::string name;
  std::vector<double> speed;
  double rate_hz;
  SparcConfig config;
  double sparc;
  double ldlj;
};

std::vector<ReferenceCase> reference_cases() {
  std::vector<ReferenceCase> cases;
  const auto at_100hz = [](auto f) {
    std::vector<double> v;
    for (int i = 0; i <= 100; ++i) v.push_back(f(i, i / 100.0));
    return v;
  };

  // The reference's doctest: t = np.arange(-1, 1, 0.01) (t_i = -1 + i delta, delta computed as
  // numpy does), move = exp(-5 t^2), fs = 100.
  {
    const double delta = (-1.0 + 0.01) - (-1.0);
    std::vector<double> v;
    for (int i = 0; i < 200; ++i) v.push_back(std::exp(-5.0 * std::pow(-1.0 + i * delta, 2)));
    cases.push_back({"doctest_gaussian", v, 100.0, {}, -1.4140312617104787, -5.8163574147563981});
  }
  // A 0.3 m minimum-jerk reach of 1 s at 100 Hz (101 samples, rest to rest).
  cases.push_back({"min_jerk_100hz",
                   at_100hz([](int, double t) { return min_jerk_speed(t, 0.0, 1.0, 0.3); }),
                   100.0,
                   {},
                   -1.405829324421465,
                   -5.3016332480981632});
  // Two overlapping sub-movements (0.2 m over 0-0.6 s, 0.1 m over 0.4-1.0 s).
  const auto two = [](int, double t) {
    return min_jerk_speed(t, 0.0, 0.6, 0.2) + min_jerk_speed(t, 0.4, 0.6, 0.1);
  };
  cases.push_back({"two_submovements_100hz",
                   at_100hz(two),
                   100.0,
                   {},
                   -1.5522023278165817,
                   -6.897582395305176});
  // The 1 s reach plus 0.02 m/s times the fixed noise table.
  cases.push_back({"noisy_100hz",
                   at_100hz([](int i, double t) {
                     return min_jerk_speed(t, 0.0, 1.0, 0.3) + 0.02 * kNoise[i];
                   }),
                   100.0,
                   {},
                   -1.399178518179492,
                   -11.086054176133342});
  // A signed signal, sin(2 pi 4 t) t (1 - t): its spectrum peaks near 4 Hz, so the band starts
  // above 0 Hz (bins 39..126) and the frequency axis is normalised by the band's width.
  cases.push_back({"signed_100hz",
                   at_100hz([](int, double t) {
                     return std::sin(2.0 * std::numbers::pi * 4.0 * t) * t * (1.0 - t);
                   }),
                   100.0,
                   {},
                   -2.5362690634475484,
                   -11.713271910610535});
  // A 0.15 m reach of 0.3 s at 1 kHz (301 samples).
  {
    std::vector<double> v;
    for (int i = 0; i <= 300; ++i) v.push_back(min_jerk_speed(i / 1000.0, 0.0, 0.3, 0.15));
    cases.push_back({"min_jerk_1khz", v, 1000.0, {}, -1.4025410803177896, -5.3153227576162703});
  }
  // The two sub-movements with padlevel 2, fc 6 Hz, amplitude threshold 0.1.
  cases.push_back({"two_submovements_config", at_100hz(two), 100.0,
                   SparcConfig{.padlevel = 2, .cutoff_hz = 6.0, .amplitude_threshold = 0.1},
                   -1.5066148658552285, -6.897582395305176});
  // The 1 s reach sampled at 15 Hz (16 samples): fc = 10 Hz lies beyond the Nyquist frequency, so
  // the reference's band f <= fc runs into the mirrored half of the spectrum (bins 0..28 of 256,
  // up to 1.64 Hz, all above the threshold).
  {
    std::vector<double> v;
    for (int i = 0; i <= 15; ++i) v.push_back(min_jerk_speed(i / 15.0, 0.0, 1.0, 0.3));
    cases.push_back(
        {"min_jerk_15hz_mirror", v, 15.0, {}, -1.4004949768068573, -5.1886066184023436});
  }
  return cases;
}

constexpr double kReferenceTolerance = 1e-6;

double sparc_of(const std::vector<double>& v, double rate_hz, const SparcConfig& config = {}) {
  return sparc(v.data(), v.size(), rate_hz, config);
}

double ldlj_of(const std::vector<double>& v, double rate_hz) {
  return ldlj_from_speed(v.data(), v.size(), rate_hz);
}

// Equal minimum-jerk sub-movements of 0.1 m over 0.6 s, one every 0.35 s, at 1 kHz, with 0.2 s of
// rest before and after.
std::vector<double> submovements(int count, double rate_hz = 1000.0) {
  const double total_s = 0.4 + 0.35 * (count - 1) + 0.6;
  const auto n = static_cast<int>(std::lround(total_s * rate_hz)) + 1;
  std::vector<double> v(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) {
    for (int s = 0; s < count; ++s) v[i] += min_jerk_speed(i / rate_hz, 0.2 + 0.35 * s, 0.6, 0.1);
  }
  return v;
}

std::vector<double> min_jerk_profile(double duration_s, double rate_hz, double distance_m) {
  const auto n = static_cast<int>(std::lround(duration_s * rate_hz)) + 1;
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(min_jerk_speed(i / rate_hz, 0.0, duration_s, distance_m));
  return v;
}

// A long irregular speed profile: 10 s at 1 kHz of overlapping sub-movements plus small noise
// from a fixed linear congruential sequence, never negative.
std::vector<double> long_irregular_profile(std::uint32_t seed) {
  std::vector<double> v(10000, 0.0);
  std::uint32_t state = seed;
  const auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return static_cast<double>(state >> 8) / 16777216.0;
  };
  for (int s = 0; s < 12; ++s) {
    const double start = 8.5 * next();
    const double duration = 0.4 + 1.1 * next();
    const double distance = 0.02 + 0.2 * next();
    for (int i = 0; i < 10000; ++i) v[i] += min_jerk_speed(i / 1000.0, start, duration, distance);
  }
  for (double& x : v) x += 0.003 * next();
  return v;
}

TEST(Sparc, MatchesTheReferenceDoctestToItsFiveDecimals) {
  const ReferenceCase c = reference_cases().front();
  ASSERT_EQ(c.name, "doctest_gaussian");
  EXPECT_NEAR(sparc_of(c.speed, c.rate_hz), -1.41403, 5e-6);
}

TEST(Sparc, MatchesIndependentReferenceValues) {
  for (const ReferenceCase& c : reference_cases()) {
    EXPECT_NEAR(sparc_of(c.speed, c.rate_hz, c.config), c.sparc, kReferenceTolerance) << c.name;
  }
}

TEST(Sparc, BothSpectrumMethodsMatchTheReferenceValues) {
  for (const ReferenceCase& c : reference_cases()) {
    for (const auto method : {detail::SparcSpectrum::kFullFft, detail::SparcSpectrum::kZoom}) {
      EXPECT_NEAR(detail::sparc(c.speed.data(), c.speed.size(), c.rate_hz, c.config, method),
                  c.sparc, kReferenceTolerance)
          << c.name << " method " << static_cast<int>(method);
    }
  }
}

TEST(Sparc, ZoomAndFullFftAgreeOnLongIrregularMovements) {
  for (const std::uint32_t seed : {1u, 2u, 3u}) {
    const std::vector<double> v = long_irregular_profile(seed);
    const double full =
        detail::sparc(v.data(), v.size(), 1000.0, {}, detail::SparcSpectrum::kFullFft);
    const double zoom = detail::sparc(v.data(), v.size(), 1000.0, {}, detail::SparcSpectrum::kZoom);
    EXPECT_TRUE(std::isfinite(full));
    EXPECT_NEAR(zoom, full, 1e-9) << "seed " << seed;
    EXPECT_EQ(sparc(v.data(), v.size(), 1000.0), zoom) << "the automatic choice is the zoom";
  }
}

// The zoom keeps a few plans per thread and drops them all when it needs more, or after a very
// long movement; none of that may change a value.
TEST(Sparc, RepeatedCallsOfManyLengthsGiveIdenticalValues) {
  const std::vector<double> lengths_s = {0.3, 0.8, 1.5, 2.9, 4.0, 6.5, 12.0, 65.0};
  std::vector<double> first;
  for (const double length_s : lengths_s) {
    first.push_back(sparc_of(min_jerk_profile(length_s, 1000.0, 0.3), 1000.0));
  }
  for (std::size_t i = lengths_s.size(); i-- > 0;) {
    EXPECT_EQ(sparc_of(min_jerk_profile(lengths_s[i], 1000.0, 0.3), 1000.0), first[i])
        << lengths_s[i] << " s";
    EXPECT_NEAR(first[i], -1.40, 0.01) << lengths_s[i] << " s";
  }
}

// The reference code gives about -1.40 for a minimum-jerk speed profile (-1.414 for its doctest
// Gaussian), whatever its duration and sample rate, as long as fc does not cut the band.
TEST(Sparc, MinimumJerkReachIsAboutMinusOnePointFour) {
  for (const auto& [duration_s, rate_hz] :
       {std::pair{1.0, 1000.0}, std::pair{0.5, 1000.0}, std::pair{2.0, 200.0}}) {
    EXPECT_NEAR(sparc_of(min_jerk_profile(duration_s, rate_hz, 0.3), rate_hz), -1.40, 0.01)
        << duration_s << " s at " << rate_hz << " Hz";
  }
}

TEST(Sparc, MoreSubmovementsAreLessSmooth) {
  double previous = 0.0;
  for (int count = 1; count <= 5; ++count) {
    const double s = sparc_of(submovements(count), 1000.0);
    EXPECT_LT(s, previous) << count << " sub-movements";
    previous = s;
  }
}

TEST(Sparc, IndependentOfTheSpeedScale) {
  for (const ReferenceCase& c : reference_cases()) {
    std::vector<double> tripled = c.speed;
    for (double& x : tripled) x *= 3.0;
    EXPECT_NEAR(sparc_of(tripled, c.rate_hz, c.config), sparc_of(c.speed, c.rate_hz, c.config),
                1e-12)
        << c.name;
  }
}

TEST(Sparc, AboutTheSameForTheSameShapeAtAnotherDurationAndRate) {
  const double reference = sparc_of(submovements(2, 1000.0), 1000.0);
  // The same movement twice as slow (time scaled by 2) at 500 Hz and at 2 kHz.
  for (const double rate_hz : {500.0, 2000.0}) {
    const double total_s = 2.0 * (0.4 + 0.35 + 0.6);
    const auto n = static_cast<int>(std::lround(total_s * rate_hz)) + 1;
    std::vector<double> slow(static_cast<std::size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) {
      const double t = i / rate_hz;
      slow[i] = min_jerk_speed(t, 0.4, 1.2, 0.1) + min_jerk_speed(t, 1.1, 1.2, 0.1);
    }
    EXPECT_NEAR(sparc_of(slow, rate_hz), reference, 0.02) << rate_hz << " Hz";
  }
}

TEST(Sparc, NanWithoutAMovement) {
  const std::vector<double> one = {0.2};
  const std::vector<double> still(500, 0.0);
  EXPECT_TRUE(std::isnan(sparc_of(one, 1000.0)));
  EXPECT_TRUE(std::isnan(sparc(nullptr, 0, 1000.0)));
  EXPECT_TRUE(std::isnan(sparc_of(still, 1000.0)));
}

TEST(Sparc, NanForInvalidInputOrConfiguration) {
  std::vector<double> v = min_jerk_profile(1.0, 100.0, 0.3);
  EXPECT_TRUE(std::isnan(sparc_of(v, 0.0)));
  EXPECT_TRUE(std::isnan(sparc_of(v, -100.0)));
  EXPECT_TRUE(std::isnan(sparc_of(v, std::nan(""))));
  EXPECT_TRUE(std::isnan(sparc_of(v, 100.0, SparcConfig{.padlevel = -1})));
  EXPECT_TRUE(std::isnan(sparc_of(v, 100.0, SparcConfig{.cutoff_hz = -1.0})));
  // No bin of the normalised spectrum reaches a threshold above 1 (the reference raises).
  EXPECT_TRUE(std::isnan(sparc_of(v, 100.0, SparcConfig{.amplitude_threshold = 1.5})));
  v[40] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isnan(sparc_of(v, 100.0)));
}

TEST(Sparc, ZeroWhenOnlyTheZeroHertzBinIsSelected) {
  // df = 100 / 2048 Hz: a cut-off below it leaves one bin, and the reference's arc is empty.
  const std::vector<double> v = min_jerk_profile(1.0, 100.0, 0.3);
  EXPECT_EQ(sparc_of(v, 100.0, SparcConfig{.cutoff_hz = 0.01}), 0.0);
}

TEST(Sparc, ShortestMovementHasAValue) {
  const std::vector<double> two = {0.1, 0.3};
  EXPECT_TRUE(std::isfinite(sparc_of(two, 100.0)));
}

TEST(Ldlj, MatchesTheReferenceDoctestsToTheirFiveDecimals) {
  const ReferenceCase c = reference_cases().front();
  ASSERT_EQ(c.name, "doctest_gaussian");
  const double ldlj = ldlj_of(c.speed, c.rate_hz);
  EXPECT_NEAR(ldlj, -5.81636, 5e-6);
  EXPECT_NEAR(-std::exp(-ldlj), -335.74684, 5e-6);  // dimensionless jerk DJ = -exp(-LDLJ)
}

TEST(Ldlj, MatchesIndependentReferenceValues) {
  for (const ReferenceCase& c : reference_cases()) {
    EXPECT_NEAR(ldlj_of(c.speed, c.rate_hz), c.ldlj, kReferenceTolerance) << c.name;
  }
}

TEST(Ldlj, MoreSubmovementsAreLessSmooth) {
  double previous = 0.0;
  for (int count = 1; count <= 5; ++count) {
    const double l = ldlj_of(submovements(count), 1000.0);
    EXPECT_LT(l, previous) << count << " sub-movements";
    previous = l;
  }
}

TEST(Ldlj, IndependentOfTheSpeedScale) {
  for (const ReferenceCase& c : reference_cases()) {
    std::vector<double> tripled = c.speed;
    for (double& x : tripled) x *= 3.0;
    EXPECT_NEAR(ldlj_of(tripled, c.rate_hz), ldlj_of(c.speed, c.rate_hz), 1e-12) << c.name;
  }
}

// Continuous minimum jerk: DJ = -(T^3 / v_peak^2) integral (d^2 v / dt^2)^2 dt = -204.8,
// LDLJ = -ln 204.8 = -5.322 for any duration and distance; the sampled value approaches it.
TEST(Ldlj, AboutTheSameForTheSameShapeAtAnotherDurationAndRate) {
  const double continuous = -std::log(204.8);
  for (const auto& [duration_s, rate_hz] : {std::pair{1.0, 100.0}, std::pair{0.4, 1000.0},
                                            std::pair{2.5, 1000.0}, std::pair{1.0, 250.0}}) {
    EXPECT_NEAR(ldlj_of(min_jerk_profile(duration_s, rate_hz, 0.2), rate_hz), continuous, 0.03)
        << duration_s << " s at " << rate_hz << " Hz";
  }
}

// With the reference's conventions (T = N dt, jerk = second difference / dt^2, sum times dt),
// DJ = -N^3 sum (second difference)^2 / v_peak^2: the sample rate cancels exactly.
TEST(Ldlj, TheSampleRateCancels) {
  const std::vector<double> v = submovements(3);
  EXPECT_NEAR(ldlj_of(v, 1000.0), ldlj_of(v, 37.0), 1e-12);
}

TEST(Ldlj, NanWithoutAMovement) {
  const std::vector<double> two = {0.1, 0.3};
  const std::vector<double> still(500, 0.0);
  EXPECT_TRUE(std::isnan(ldlj_of(two, 1000.0)));
  EXPECT_TRUE(std::isnan(ldlj_from_speed(nullptr, 0, 1000.0)));
  EXPECT_TRUE(std::isnan(ldlj_of(still, 1000.0)));
}

TEST(Ldlj, NanForInvalidInput) {
  std::vector<double> v = min_jerk_profile(1.0, 100.0, 0.3);
  EXPECT_TRUE(std::isnan(ldlj_of(v, 0.0)));
  EXPECT_TRUE(std::isnan(ldlj_of(v, std::numeric_limits<double>::infinity())));
  v[40] = std::nan("");
  EXPECT_TRUE(std::isnan(ldlj_of(v, 100.0)));
}

TEST(Ldlj, InfiniteWithoutJerkAsInTheReference) {
  const std::vector<double> constant(50, 0.2);
  EXPECT_EQ(ldlj_of(constant, 100.0), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace bead::engine
