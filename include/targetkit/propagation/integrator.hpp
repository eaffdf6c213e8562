#pragma once
/// @file Adaptive Dormand-Prince 8(5,3) integrator (DOP853, Hairer, Norsett & Wanner 1993,
/// section II.10) on fixed-size Eigen states, with its 7th-order dense output. No heap
/// allocation: every stage lives in the stepper object (on the caller's stack).
///
/// A System supplies the right-hand side and the error norm of one state type Y (a fixed-size
/// Eigen matrix); see variational.hpp for the state-only and state + STM systems:
///   using Y = ...;
///   void operator()(double t, const Y& y, Y& dydt) const;
///   double error(const Y& e5, const Y& e3, const Y& y0, const Y& y1, double abs_h,
///                double rel_tol, double abs_tol) const;    // DOP853 combined estimate
///   double norm(const Y& v, const Y& yref, double rel_tol, double abs_tol) const;  // scaled RMS
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "targetkit/core/error.hpp"
#include "targetkit/core/types.hpp"
#include "targetkit/propagation/dop853_coefficients.hpp"

namespace targetkit::propagation {

/// Integrator settings. Tolerances act per component on the scale
/// sk = abs_tol + rel_tol * max(|y_old|, |y_new|) (Hairer's norm).
struct IntegratorOptions {
  double rel_tol = 1e-12;     ///< relative tolerance (> 0)
  double abs_tol = 1e-12;     ///< absolute tolerance (>= 0) in state units
  double initial_step = 0.0;  ///< |h0| in time units; 0: automatic (Hairer's starting step)
  double max_step = 0.0;      ///< largest |h|; 0: none
  long max_steps = 1000000;   ///< accepted + rejected steps before NumericalError
  /// With the STM, control the error of the STM block as well as the state (max of the two
  /// scaled norms). false: the STM rides on the state's steps.
  bool stm_error_control = true;
};

/// Counters of one integration.
struct IntegrationStats {
  long steps = 0;        ///< accepted steps
  long rejected = 0;     ///< rejected steps
  long evaluations = 0;  ///< right-hand-side evaluations (dense-output stages included)
};

/// @throws InputError naming the offending field: rel_tol > 0 and finite, abs_tol >= 0,
/// initial_step >= 0, max_step >= 0, max_steps >= 1.
void validate(const IntegratorOptions& options);

/// The 7th-order continuous extension of one accepted DOP853 step on [t_begin, t_end].
template <class Y>
class DenseStep {
 public:
  [[nodiscard]] double t_begin() const { return t0_; }
  [[nodiscard]] double t_end() const { return t0_ + h_; }
  /// y(t); t should lie in the step (it extrapolates otherwise).
  void evaluate(double t, Y& y) const {
    const double s = (t - t0_) / h_;
    const double s1 = 1.0 - s;
    y = r_[0] +
        s * (r_[1] +
             s1 * (r_[2] + s * (r_[3] + s1 * (r_[4] + s * (r_[5] + s1 * (r_[6] + s * r_[7]))))));
  }
  [[nodiscard]] Y operator()(double t) const {
    Y y;
    evaluate(t, y);
    return y;
  }

 private:
  template <class S>
  friend class Dop853;
  double t0_ = 0.0;
  double h_ = 1.0;
  Y r_[8];
};

/// DOP853 stepper bound to a system. Use integrate(); inside the observer the accessors
/// t_previous(), t_current(), y_previous(), y_current() and dense() describe the step just
/// accepted.
template <class System>
class Dop853 {
 public:
  using Y = typename System::Y;

  /// @throws InputError for invalid options (see validate()).
  Dop853(const System& system, const IntegratorOptions& options) : sys_(system), opt_(options) {
    validate(options);
  }

  /// Integrates from (t0, y) to t1 (either direction), ending exactly at t1. After each
  /// accepted step calls observer(*this) -> bool; false stops the integration there.
  /// On return y holds the state at the returned time (t1 unless stopped).
  /// @throws InputError for non-finite t0, t1 or y; NumericalError on step-size underflow,
  /// too many steps, or a non-finite derivative that step-size reduction cannot cure.
  template <class Observer>
  double integrate(double t0, Y& y, double t1, Observer&& observer);

  /// Integrates without an observer.
  double integrate(double t0, Y& y, double t1) {
    return integrate(t0, y, t1, [](const Dop853&) { return true; });
  }

  [[nodiscard]] const IntegrationStats& stats() const { return stats_; }
  [[nodiscard]] double t_previous() const { return t_prev_; }
  [[nodiscard]] double t_current() const { return t_; }
  [[nodiscard]] const Y& y_previous() const { return y_prev_; }
  [[nodiscard]] const Y& y_current() const { return y_; }
  /// Dense output of the last accepted step (computed on first request: 3 extra evaluations).
  const DenseStep<Y>& dense() const {
    if (!dense_ready_) prepare_dense();
    return dense_;
  }

 private:
  void eval(double t, const Y& y, Y& dy) const {
    ++stats_.evaluations;
    sys_(t, y, dy);
  }
  double initial_step(double t0, double dir, double hmax) const;
  double attempt(double t, double hs);  // fills ynew_, returns the error norm
  void prepare_dense() const;

  System sys_;
  IntegratorOptions opt_;
  mutable IntegrationStats stats_;
  // Stage derivatives k_[0..15] = stages 1..16.
  mutable Y k_[16];
  mutable Y ytmp_;
  Y y_, y_prev_, ynew_;
  double t_ = 0.0, t_prev_ = 0.0, h_signed_ = 0.0;
  mutable DenseStep<Y> dense_;
  mutable bool dense_ready_ = false;
};

namespace detail {
/// DOP853 combined error norm of one block (Hairer's err with the 5th and 3rd-order estimates).
template <class E5, class E3, class Ya, class Yb>
double dop853_block_error(const E5& e5, const E3& e3, const Ya& ya, const Yb& yb, double abs_h,
                          double rel_tol, double abs_tol) {
  const auto sk = abs_tol + rel_tol * ya.cwiseAbs().cwiseMax(yb.cwiseAbs()).array();
  const double s5 = (e5.array() / sk).square().sum();
  const double s3 = (e3.array() / sk).square().sum();
  double den = s5 + 0.01 * s3;
  if (den <= 0.0) den = 1.0;
  return abs_h * s5 / std::sqrt(static_cast<double>(e5.size()) * den);
}
/// Scaled RMS norm of one block.
template <class V, class Yr>
double scaled_rms(const V& v, const Yr& yref, double rel_tol, double abs_tol) {
  const auto sk = abs_tol + rel_tol * yref.cwiseAbs().array();
  return std::sqrt((v.array() / sk).square().sum() / static_cast<double>(v.size()));
}
}  // namespace detail

// ---------------------------------------------------------------------------------------------

template <class System>
double Dop853<System>::initial_step(double t0, double dir, double hmax) const {
  // Hairer, Norsett & Wanner, section II.4 "Starting step size" (order 8).
  const double dnf = sys_.norm(k_[0], y_, opt_.rel_tol, opt_.abs_tol);
  const double dny = sys_.norm(y_, y_, opt_.rel_tol, opt_.abs_tol);
  double h = (dnf <= 1e-5 || dny <= 1e-5) ? 1e-6 : 0.01 * dny / dnf;
  h = std::min(h, hmax);
  ytmp_ = y_ + (dir * h) * k_[0];
  eval(t0 + dir * h, ytmp_, k_[1]);
  const double der2 = sys_.norm(k_[1] - k_[0], y_, opt_.rel_tol, opt_.abs_tol) / h;
  const double der12 = std::max(std::abs(der2), dnf);
  const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 1.0 / 8.0);
  return std::min({100.0 * h, h1, hmax});
}

template <class System>
double Dop853<System>::attempt(double t, double hs) {
  using namespace dop853;
  const Y& k1 = k_[0];
  Y* k = k_;
  ytmp_ = y_ + hs * a21 * k1;
  eval(t + c2 * hs, ytmp_, k[1]);
  ytmp_ = y_ + hs * (a31 * k1 + a32 * k[1]);
  eval(t + c3 * hs, ytmp_, k[2]);
  ytmp_ = y_ + hs * (a41 * k1 + a43 * k[2]);
  eval(t + c4 * hs, ytmp_, k[3]);
  ytmp_ = y_ + hs * (a51 * k1 + a53 * k[2] + a54 * k[3]);
  eval(t + c5 * hs, ytmp_, k[4]);
  ytmp_ = y_ + hs * (a61 * k1 + a64 * k[3] + a65 * k[4]);
  eval(t + c6 * hs, ytmp_, k[5]);
  ytmp_ = y_ + hs * (a71 * k1 + a74 * k[3] + a75 * k[4] + a76 * k[5]);
  eval(t + c7 * hs, ytmp_, k[6]);
  ytmp_ = y_ + hs * (a81 * k1 + a84 * k[3] + a85 * k[4] + a86 * k[5] + a87 * k[6]);
  eval(t + c8 * hs, ytmp_, k[7]);
  ytmp_ = y_ + hs * (a91 * k1 + a94 * k[3] + a95 * k[4] + a96 * k[5] + a97 * k[6] + a98 * k[7]);
  eval(t + c9 * hs, ytmp_, k[8]);
  ytmp_ = y_ + hs * (a101 * k1 + a104 * k[3] + a105 * k[4] + a106 * k[5] + a107 * k[6] +
                     a108 * k[7] + a109 * k[8]);
  eval(t + c10 * hs, ytmp_, k[9]);
  ytmp_ = y_ + hs * (a111 * k1 + a114 * k[3] + a115 * k[4] + a116 * k[5] + a117 * k[6] +
                     a118 * k[7] + a119 * k[8] + a1110 * k[9]);
  eval(t + c11 * hs, ytmp_, k[10]);
  ytmp_ = y_ + hs * (a121 * k1 + a124 * k[3] + a125 * k[4] + a126 * k[5] + a127 * k[6] +
                     a128 * k[7] + a129 * k[8] + a1210 * k[9] + a1211 * k[10]);
  eval(t + hs, ytmp_, k[11]);
  // 8th-order increment (stored in k[12] temporarily; stage 13 overwrites it once accepted).
  k[12] = b1 * k1 + b6 * k[5] + b7 * k[6] + b8 * k[7] + b9 * k[8] + b10 * k[9] + b11 * k[10] +
          b12 * k[11];
  ynew_ = y_ + hs * k[12];
  // Error estimates: 3rd order (b - bhh) in ytmp_, 5th order in k[13] (scratch).
  ytmp_ = k[12] - bhh1 * k1 - bhh2 * k[8] - bhh3 * k[11];
  k[13] = er1 * k1 + er6 * k[5] + er7 * k[6] + er8 * k[7] + er9 * k[8] + er10 * k[9] +
          er11 * k[10] + er12 * k[11];
  const double err = sys_.error(k[13], ytmp_, y_, ynew_, std::abs(hs), opt_.rel_tol, opt_.abs_tol);
  return std::isfinite(err) && ynew_.allFinite() ? err : std::numeric_limits<double>::infinity();
}

template <class System>
void Dop853<System>::prepare_dense() const {
  using namespace dop853;
  // Called after acceptance: k_[0] = f(t_prev, y_prev), k_[5..11] stages 6..12,
  // k_[12] = f(t, y) (stage 13). Stages 14-16 go to k_[13..15].
  const double hs = h_signed_;
  const double t = t_prev_;
  const Y* k = k_;
  ytmp_ = y_prev_ + hs * (a141 * k[0] + a147 * k[6] + a148 * k[7] + a149 * k[8] + a1410 * k[9] +
                          a1411 * k[10] + a1412 * k[11] + a1413 * k[12]);
  eval(t + c14 * hs, ytmp_, k_[13]);
  ytmp_ = y_prev_ + hs * (a151 * k[0] + a156 * k[5] + a157 * k[6] + a158 * k[7] + a1511 * k[10] +
                          a1512 * k[11] + a1513 * k[12] + a1514 * k[13]);
  eval(t + c15 * hs, ytmp_, k_[14]);
  ytmp_ = y_prev_ + hs * (a161 * k[0] + a166 * k[5] + a167 * k[6] + a168 * k[7] + a169 * k[8] +
                          a1613 * k[12] + a1614 * k[13] + a1615 * k[14]);
  eval(t + c16 * hs, ytmp_, k_[15]);
  Y* r = dense_.r_;
  r[0] = y_prev_;
  r[1] = y_ - y_prev_;
  r[2] = hs * k[0] - r[1];
  r[3] = r[1] - hs * k[12] - r[2];
  r[4] = hs *
         (d41 * k[0] + d46 * k[5] + d47 * k[6] + d48 * k[7] + d49 * k[8] + d410 * k[9] +
          d411 * k[10] + d412 * k[11] + d413 * k[12] + d414 * k[13] + d415 * k[14] + d416 * k[15]);
  r[5] = hs *
         (d51 * k[0] + d56 * k[5] + d57 * k[6] + d58 * k[7] + d59 * k[8] + d510 * k[9] +
          d511 * k[10] + d512 * k[11] + d513 * k[12] + d514 * k[13] + d515 * k[14] + d516 * k[15]);
  r[6] = hs *
         (d61 * k[0] + d66 * k[5] + d67 * k[6] + d68 * k[7] + d69 * k[8] + d610 * k[9] +
          d611 * k[10] + d612 * k[11] + d613 * k[12] + d614 * k[13] + d615 * k[14] + d616 * k[15]);
  r[7] = hs *
         (d71 * k[0] + d76 * k[5] + d77 * k[6] + d78 * k[7] + d79 * k[8] + d710 * k[9] +
          d711 * k[10] + d712 * k[11] + d713 * k[12] + d714 * k[13] + d715 * k[14] + d716 * k[15]);
  dense_.t0_ = t_prev_;
  dense_.h_ = hs;
  dense_ready_ = true;
}

template <class System>
template <class Observer>
double Dop853<System>::integrate(double t0, Y& y, double t1, Observer&& observer) {
  if (!std::isfinite(t0) || !std::isfinite(t1)) {
    throw InputError("integrate: t0 and t1 must be finite");
  }
  if (!y.allFinite()) throw InputError("integrate: initial state must be finite");
  stats_ = IntegrationStats{};
  y_ = y;
  t_ = t0;
  t_prev_ = t0;
  y_prev_ = y;
  dense_ready_ = false;
  if (t1 == t0) return t0;
  const double dir = t1 > t0 ? 1.0 : -1.0;
  const double span = std::abs(t1 - t0);
  const double hmax = opt_.max_step > 0.0 ? std::min(opt_.max_step, span) : span;
  eval(t0, y_, k_[0]);
  if (!k_[0].allFinite()) throw NumericalError("integrate: non-finite derivative at t0");
  double h =
      opt_.initial_step > 0.0 ? std::min(opt_.initial_step, hmax) : initial_step(t0, dir, hmax);
  const double eps = std::numeric_limits<double>::epsilon();
  bool last_rejected = false;
  for (;;) {
    if (stats_.steps + stats_.rejected >= opt_.max_steps) {
      throw NumericalError("integrate: more than max_steps = " + std::to_string(opt_.max_steps) +
                           " steps before reaching t1; stopped at t = " + message_number(t_));
    }
    bool last = false;
    const double remaining = std::abs(t1 - t_);
    if (1.01 * h >= remaining) {
      h = remaining;  // the final step may be as short as the arc requires
      last = true;
    } else if (h < 16.0 * eps * std::max(std::abs(t_), span)) {
      throw NumericalError("integrate: step size underflow (|h| = " + message_number(h) +
                           ") at t = " + message_number(t_));
    }
    const double hs = dir * h;
    const double err = attempt(t_, hs);
    if (err <= 1.0) {
      const double t_new = last ? t1 : t_ + hs;
      eval(t_new, ynew_, k_[12]);  // stage 13 = first stage of the next step (FSAL)
      if (!k_[12].allFinite()) {
        // Derivative blew up at the new point: treat as a rejection.
        ++stats_.rejected;
        h *= 0.25;
        last_rejected = true;
        continue;
      }
      ++stats_.steps;
      y_prev_ = y_;
      t_prev_ = t_;
      y_ = ynew_;
      t_ = t_new;
      h_signed_ = hs;
      dense_ready_ = false;
      const bool go_on = observer(static_cast<const Dop853&>(*this));
      k_[0] = k_[12];
      if (!go_on || last) {
        y = y_;
        return t_;
      }
      double fac = err == 0.0 ? 6.0 : 0.9 * std::pow(err, -1.0 / 8.0);
      fac = std::clamp(fac, 0.333, 6.0);
      if (last_rejected) fac = std::min(fac, 1.0);
      h = std::min(h * fac, hmax);
      last_rejected = false;
    } else {
      ++stats_.rejected;
      const double fac =
          std::isfinite(err) ? std::max(0.9 * std::pow(err, -1.0 / 8.0), 0.333) : 0.25;
      h *= fac;
      last_rejected = true;
    }
  }
}

}  // namespace targetkit::propagation
