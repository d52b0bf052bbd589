#include "engine/analysis/smoothness.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <numbers>
#include <unsupported/Eigen/FFT>
#include <vector>

namespace bead::engine {
namespace {

using Complex = std::complex<double>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Eigen's FFT takes an int size; 2^30 bins is far beyond any movement.
constexpr int kMaxFftLog2 = 30;

bool all_finite(const double* v, std::size_t n) {
  return std::all_of(v, v + n, [](double x) { return std::isfinite(x); });
}

// The magnitude spectrum |V(f_k)| of the nfft-point DFT of v (zero padded) on the bins
// k = 0..k_max, and its peak over all nfft bins.
struct Band {
  std::vector<double> magnitude;
  double peak = 0.0;
};

// The whole spectrum by one real FFT of nfft points. Any signal.
Band full_fft_band(const double* v, std::size_t n, std::size_t nfft, std::size_t k_max) {
  std::vector<double> padded(nfft, 0.0);
  std::copy(v, v + n, padded.begin());
  Eigen::FFT<double> fft;
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<Complex> half;  // bins 0..nfft/2; bin nfft - k mirrors bin k (real signal)
  fft.fwd(half, padded);
  double peak_squared = 0.0;
  for (const Complex& c : half) peak_squared = std::max(peak_squared, std::norm(c));
  Band band;
  band.peak = std::sqrt(peak_squared);
  band.magnitude.resize(k_max + 1);
  for (std::size_t k = 0; k <= k_max; ++k) {
    band.magnitude[k] = std::abs(half[std::min(k, nfft - k)]);
  }
  return band;
}

// Smallest 2^a m >= n with m one of 1, 9, 5, 45, 3, 25, 27, 15 (1, 1.125, 1.25, 1.41, 1.5,
// 1.56, 1.69, 1.88 times a power of two): at most 12.5% above n, and products of radices 2, 3, 4
// and 5, which kissfft transforms as fast per point as powers of two.
std::size_t fft_size_at_least(std::size_t n) {
  std::size_t best = std::bit_ceil(n);
  for (const std::size_t odd : {3, 5, 9, 15, 25, 27, 45}) {
    best = std::min(best, odd * std::bit_ceil((n + odd - 1) / odd));
  }
  return best;
}

// The chirp w_m = exp(-i pi m^2 / nfft). It only depends on m^2 mod 2 nfft, which is exact in
// integers; exp(-i pi r / nfft) is the product of two small tables indexed by r's high and low
// bits, so a chirp of any length costs about 2 sqrt(2 nfft) sin/cos.
class Chirp {
 public:
  explicit Chirp(std::size_t nfft) : period_mask_(2 * nfft - 1) {
    const int period_log2 = std::countr_zero(2 * nfft);
    low_bits_ = period_log2 / 2;
    const std::size_t low_count = std::size_t{1} << low_bits_;
    const std::size_t high_count = (2 * nfft) >> low_bits_;
    const double per_step = -std::numbers::pi / static_cast<double>(nfft);
    low_.resize(low_count);
    for (std::size_t j = 0; j < low_count; ++j) {
      low_[j] = std::polar(1.0, per_step * static_cast<double>(j));
    }
    high_.resize(high_count);
    for (std::size_t j = 0; j < high_count; ++j) {
      high_[j] = std::polar(1.0, per_step * static_cast<double>(j << low_bits_));
    }
  }

  Complex operator()(std::uint64_t m) const {
    const std::uint64_t r = (m * m) & period_mask_;
    return high_[r >> low_bits_] * low_[r & ((std::uint64_t{1} << low_bits_) - 1)];
  }

 private:
  std::uint64_t period_mask_;
  int low_bits_ = 0;
  std::vector<Complex> low_;
  std::vector<Complex> high_;
};

// The chirp z-transform (Bluestein) of only the bins 0..k_max: with W = exp(-2 pi i / nfft) and
// nk = (n^2 + k^2 - (k - n)^2) / 2,
//   V(k) = sum_n v_n W^(nk) = w_k sum_n (v_n w_n) conj(w_(k-n)),
// a linear convolution of (v_n w_n) with the kernel conj(w_m), computed circularly on
// L >= N + k_max points: L is about N (1 + 2^padlevel fc / fs) instead of nfft = 2^padlevel N.
// |w_k| = 1, so |V(k)| is the convolution's magnitude.
//
// The kernel is needed on m = -(N - 1)..k_max; filling all of m = -(L - k_max - 1)..k_max instead
// changes nothing (those taps only meet zero padding) and makes the kernel's spectrum depend on
// (nfft, k_max, L) alone, so a plan computes it once for every movement of about the same length.
struct ZoomPlan {
  std::size_t nfft = 0;
  std::size_t k_max = 0;
  std::size_t l = 0;
  std::vector<Complex> chirp;            // w_m for m = 0..L - k_max - 1 (>= N - 1)
  std::vector<Complex> kernel_spectrum;  // FFT_L of the kernel
};

// Per thread, kept between calls: fresh pages and twiddles cost more than the FFTs themselves.
// At most kMaxZoomPlans plans (about 48 L bytes each with Eigen's twiddles); when a new one is
// needed beyond that, or L exceeds kMaxKeptZoomSize (a minute at 1 kHz), all are dropped.
struct ZoomWorkspace {
  Eigen::FFT<double> fft;  // keeps the twiddles of each size
  std::vector<ZoomPlan> plans;
  std::vector<Complex> x;
  std::vector<Complex> y;
};
constexpr std::size_t kMaxZoomPlans = 4;
constexpr std::size_t kMaxKeptZoomSize = std::size_t{1} << 16;

ZoomWorkspace& zoom_workspace() {
  thread_local ZoomWorkspace workspace;
  return workspace;
}

const ZoomPlan& zoom_plan(ZoomWorkspace& ws, std::size_t nfft, std::size_t k_max, std::size_t l) {
  for (const ZoomPlan& p : ws.plans) {
    if (p.nfft == nfft && p.k_max == k_max && p.l == l) return p;
  }
  if (ws.plans.size() >= kMaxZoomPlans) {
    ws.plans.clear();
    ws.fft.impl().clear();
  }
  ZoomPlan& plan = ws.plans.emplace_back();
  plan.nfft = nfft;
  plan.k_max = k_max;
  plan.l = l;
  const Chirp w(nfft);
  const std::size_t taps_before = l - k_max - 1;  // kernel taps at m = -1..-taps_before
  plan.chirp.resize(std::max(k_max, taps_before) + 1);
  for (std::size_t m = 0; m < plan.chirp.size(); ++m) plan.chirp[m] = w(m);
  ws.x.assign(l, Complex(0.0, 0.0));
  for (std::size_t m = 0; m <= k_max; ++m) ws.x[m] = std::conj(plan.chirp[m]);
  for (std::size_t m = 1; m <= taps_before; ++m) ws.x[l - m] = std::conj(plan.chirp[m]);
  plan.kernel_spectrum.resize(l);
  ws.fft.fwd(plan.kernel_spectrum.data(), ws.x.data(), static_cast<Eigen::Index>(l));
  return plan;
}

// For a non-negative v, |V(k)| <= sum |v_n| = V(0): the peak of the whole spectrum is the 0 Hz bin.
Band zoom_band(const double* v, std::size_t n, std::size_t nfft, std::size_t k_max) {
  const std::size_t l = fft_size_at_least(n + k_max);
  const auto size = static_cast<Eigen::Index>(l);
  ZoomWorkspace& ws = zoom_workspace();
  const ZoomPlan& plan = zoom_plan(ws, nfft, k_max, l);

  ws.x.assign(l, Complex(0.0, 0.0));
  for (std::size_t j = 0; j < n; ++j) ws.x[j] = v[j] * plan.chirp[j];
  ws.y.resize(l);
  ws.fft.fwd(ws.y.data(), ws.x.data(), size);
  // The inverse FFT of the product as conj(FFT(conj(.))) / L, so that one forward plan of the
  // size serves both transforms.
  for (std::size_t j = 0; j < l; ++j) ws.y[j] = std::conj(ws.y[j] * plan.kernel_spectrum[j]);
  ws.fft.fwd(ws.x.data(), ws.y.data(), size);

  Band band;
  band.magnitude.resize(k_max + 1);
  const double inverse_l = 1.0 / static_cast<double>(l);
  for (std::size_t k = 0; k <= k_max; ++k) band.magnitude[k] = std::abs(ws.x[k]) * inverse_l;
  double sum = 0.0;
  for (std::size_t j = 0; j < n; ++j) sum += v[j];
  band.peak = std::max(sum, *std::max_element(band.magnitude.begin(), band.magnitude.end()));

  if (l > kMaxKeptZoomSize) ws = ZoomWorkspace{};  // an unusually long movement: give it back
  return band;
}

// Rough operation counts of the two ways (the zoom with a new plan: three FFTs of L). For 10 s at
// 1 kHz: L = 12800 against nfft = 262144.
bool zoom_is_faster(std::size_t n, std::size_t nfft, std::size_t k_max) {
  const auto cost = [](double size) { return size * std::log2(std::max(size, 2.0)); };
  const double l = static_cast<double>(fft_size_at_least(n + k_max));
  return 3.0 * cost(l) < cost(0.5 * static_cast<double>(nfft));
}

}  // namespace

namespace detail {

// SPARC (JNER 2015; the arc length itself from TBME 2012):
//   SPARC = - integral_0^omega_c sqrt( (1 / omega_c)^2 + (d V-hat(omega) / d omega)^2 ) d omega,
//   V-hat(omega) = V(omega) / V(0) the Fourier magnitude spectrum of the speed, normalised,
//   omega_c = min{ omega_c^max, min{ omega : V-hat(r) < V-bar for all r > omega } }.
// Discretised as in the reference code:
//   nfft = 2^(ceil(log2 N) + padlevel), f_k = k fs / nfft, Mf_k = |DFT_nfft(v)_k| / max_k |..|;
//   the bins with f_k <= fc; among them the first (i0) and last (i1) with Mf_k >= V-bar;
//   SPARC = - sum_{k=i0}^{i1-1} sqrt( ((f_(k+1) - f_k) / (f_i1 - f_i0))^2 + (Mf_(k+1) - Mf_k)^2 ).
// For a speed profile i0 = 0 (its spectrum peaks at 0 Hz), so f_i1 - f_i0 is omega_c / 2 pi.
double sparc(const double* speed, std::size_t n, double sample_rate_hz, const SparcConfig& config,
             SparcSpectrum method) {
  if (speed == nullptr || n < 2 || !std::isfinite(sample_rate_hz) || !(sample_rate_hz > 0.0) ||
      config.padlevel < 0 || !all_finite(speed, n)) {
    return kNaN;
  }
  if (std::all_of(speed, speed + n, [](double x) { return x == 0.0; })) return kNaN;
  const bool non_negative = std::all_of(speed, speed + n, [](double x) { return x >= 0.0; });

  const auto log2_n = static_cast<int>(std::bit_width(n - 1));  // ceil(log2 N) for N >= 2
  if (log2_n + config.padlevel > kMaxFftLog2) return kNaN;
  const std::size_t nfft = std::size_t{1} << (log2_n + config.padlevel);

  // The bins f_k = k df <= fc (the reference's np.arange(0, fs, df) computes f_k as k * df). Past
  // fs / 2 they are the mirrored spectrum, which the reference then includes.
  const double df = sample_rate_hz / static_cast<double>(nfft);
  const double fc = config.cutoff_hz;
  if (!(fc >= 0.0)) return kNaN;
  const auto f = [df](std::size_t k) { return static_cast<double>(k) * df; };
  std::size_t k_max = nfft - 1;
  if (fc / df < static_cast<double>(nfft - 1)) {
    k_max = static_cast<std::size_t>(std::floor(fc / df));
    while (k_max + 1 < nfft && f(k_max + 1) <= fc) ++k_max;
    while (k_max > 0 && f(k_max) > fc) --k_max;
  }

  const bool zoom =
      non_negative && (method == SparcSpectrum::kZoom ||
                       (method == SparcSpectrum::kAuto && zoom_is_faster(n, nfft, k_max)));
  const Band band = zoom ? zoom_band(speed, n, nfft, k_max) : full_fft_band(speed, n, nfft, k_max);

  // V-hat on the band, and the bins at or above the amplitude threshold V-bar.
  std::vector<double> mf(band.magnitude.size());
  for (std::size_t k = 0; k < mf.size(); ++k) mf[k] = band.magnitude[k] / band.peak;
  const double threshold = config.amplitude_threshold;
  const auto above = [threshold](double m) { return m >= threshold; };
  const auto first = std::find_if(mf.begin(), mf.end(), above);
  if (first == mf.end()) return kNaN;
  const auto i0 = static_cast<std::size_t>(first - mf.begin());
  const auto i1 =
      static_cast<std::size_t>(mf.rend() - std::find_if(mf.rbegin(), mf.rend(), above)) - 1;

  // The arc length of (f / (f_i1 - f_i0), V-hat) from i0 to i1; no segment when i0 == i1.
  if (i0 == i1) return 0.0;
  const double width = f(i1) - f(i0);
  double arc_length = 0.0;
  for (std::size_t k = i0; k < i1; ++k) {
    const double dfreq = (f(k + 1) - f(k)) / width;
    const double dmag = mf[k + 1] - mf[k];
    arc_length += std::sqrt(dfreq * dfreq + dmag * dmag);
  }
  return -arc_length;
}

}  // namespace detail

double sparc(const double* speed, std::size_t n, double sample_rate_hz, const SparcConfig& config) {
  return detail::sparc(speed, n, sample_rate_hz, config, detail::SparcSpectrum::kAuto);
}

// LDLJ from speed (JNER 2015, after Hogan and Sternad 2009):
//   DJ = - ((t2 - t1)^3 / v_peak^2) integral_t1^t2 |d^2 v / dt^2|^2 dt,   LDLJ = - ln |DJ|.
// Discretised as in the reference code: dt = 1 / fs, duration T = N dt (N samples, not N - 1
// intervals), v_peak = max |v|, jerk j_i = diff(diff(v))_i / dt^2 (N - 2 values), the integral a
// plain sum times dt. With this convention DJ = -N^3 sum (diff2 v)^2 / v_peak^2: the sample rate
// cancels, and only the number of samples and the shape matter.
double ldlj_from_speed(const double* speed, std::size_t n, double sample_rate_hz) {
  if (speed == nullptr || n < 3 || !std::isfinite(sample_rate_hz) || !(sample_rate_hz > 0.0) ||
      !all_finite(speed, n)) {
    return kNaN;
  }
  double v_peak = 0.0;
  for (std::size_t i = 0; i < n; ++i) v_peak = std::max(v_peak, std::abs(speed[i]));
  if (v_peak == 0.0) return kNaN;

  const double dt = 1.0 / sample_rate_hz;
  const double duration = static_cast<double>(n) * dt;
  double jerk_squared_sum = 0.0;
  for (std::size_t i = 0; i + 2 < n; ++i) {
    const double jerk = ((speed[i + 2] - speed[i + 1]) - (speed[i + 1] - speed[i])) / (dt * dt);
    jerk_squared_sum += jerk * jerk;
  }
  const double scale = std::pow(duration, 3) / (v_peak * v_peak);
  const double dimensionless_jerk = -scale * jerk_squared_sum * dt;
  return -std::log(std::abs(dimensionless_jerk));
}

}  // namespace bead::engine
