#pragma once

#include <cstddef>

// Movement smoothness from a sampled speed profile (docs/architecture.md "Analysis"), as in the
// reference code of Balasubramanian, Melendez-Calderon, Roby-Brami and Burdet ("On the analysis of
// movement smoothness", JNER 2015; SPARC first in "A robust and sensitive metric for quantifying
// movement smoothness", IEEE TBME 2012; Python module smoothness.py of
// github.com/siva82kb/smoothness). Both metrics are negative and larger (closer to zero) for
// smoother movements.
//
// Degenerate input gives NaN, which the caller reports as "no movement found": fewer samples than
// the metric needs (SPARC n < 2, LDLJ n < 3), a speed that is zero throughout, a non-finite sample
// or a sample rate that is not finite and positive. Not real-time: both allocate; run after a
// trial, off the control tick.
namespace bead::engine {

// Parameter names and defaults of the reference code's spectral_arclength().
struct SparcConfig {
  int padlevel = 4;                   // zero padding: nfft = 2^(ceil(log2 N) + padlevel)
  double cutoff_hz = 10.0;            // fc: the largest cut-off, omega_c^max / 2 pi
  double amplitude_threshold = 0.05;  // V-bar, on the spectrum normalised to its peak
};

// Spectral arc length SPARC of a speed profile v[0..n) sampled at sample_rate_hz. NaN also for a
// negative padlevel or a spectrum without a bin at or above the threshold within [0, fc]; 0 when
// exactly one bin is selected (the reference's empty arc). A negative sample is allowed (the
// reference takes any signal) but takes the slow path, a full FFT of nfft points (about 30 ms
// for 10 s at 1 kHz instead of 0.5 ms); speeds are never negative.
double sparc(const double* speed, std::size_t n, double sample_rate_hz,
             const SparcConfig& config = {});

// Log dimensionless jerk LDLJ of a speed profile v[0..n) sampled at sample_rate_hz (the
// reference's log_dimensionless_jerk(), data_type 'speed'). +inf when every second difference
// of the speed is zero (a constant speed: dimensionless jerk 0), as in the reference.
double ldlj_from_speed(const double* speed, std::size_t n, double sample_rate_hz);

namespace detail {

// How sparc() obtains the spectrum's band [0, fc]. kAuto picks the faster one that applies.
// kFullFft: real FFT of all nfft points (Eigen/kissfft), any signal. kZoom: the chirp z-transform
// (Bluestein) of only the bins in [0, fc] on an FFT of about n + fc/df points, for non-negative
// signals, whose spectrum peaks at 0 Hz; falls back to the full FFT otherwise. Exposed for tests.
enum class SparcSpectrum { kAuto, kFullFft, kZoom };
double sparc(const double* speed, std::size_t n, double sample_rate_hz, const SparcConfig& config,
             SparcSpectrum method);

}  // namespace detail

}  // namespace bead::engine
