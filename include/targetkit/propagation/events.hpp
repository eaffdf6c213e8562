#pragma once
/// @file Events: sign changes of scalar functions g(t, x) along a propagation (apse, altitude,
/// entry interface, plane crossing), located by Brent's root finder (Brent 1973, "Algorithms
/// for Minimization without Derivatives", ch. 4) on the DOP853 dense output.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "targetkit/core/error.hpp"
#include "targetkit/propagation/drive.hpp"

namespace targetkit::propagation {

/// Which sign changes count.
enum class EventDirection {
  Any,         ///< both
  Increasing,  ///< g goes from < 0 to >= 0
  Decreasing   ///< g goes from > 0 to <= 0
};

/// One event function.
template <class Model>
struct Event {
  std::string name;
  std::function<double(double t, const typename Model::State& x)> g;
  EventDirection direction = EventDirection::Any;
  bool terminal = false;  ///< stop the propagation at the first occurrence
};

/// Root-finding settings.
struct EventOptions {
  /// Absolute time tolerance of a located root; 0: machine precision of the time
  /// (4 eps max(|t|, |h|)), well inside the required 1e-9 relative.
  double time_tol = 0.0;
  /// Extra dense-output samples of g inside every step (to catch two crossings in one step;
  /// 0: only the step ends are compared).
  int interior_checks = 0;
};

/// One located event.
template <class Model>
struct EventOccurrence {
  int index = -1;  ///< position in the event list
  double t = 0.0;
  typename Model::State x;
  typename Model::Jacobian stm;  ///< Phi(t, t0) (zero without the STM)
  bool increasing = false;       ///< g increased through zero
};

/// Result: the final state (at t1, or at the terminal event) and the events in time order.
template <class Model>
struct EventPropagationResult {
  PropagationResult<Model> final;
  double t_final = 0.0;
  std::vector<EventOccurrence<Model>> occurrences;
  bool terminated = false;  ///< a terminal event stopped the propagation
};

namespace detail {
/// Brent's method on [a, b] with f(a), f(b) of opposite signs (or one zero); returns the root
/// to within tol (plus 2 eps |root|).
template <class F>
double brent_root(F&& f, double a, double b, double fa, double fb, double tol) {
  const double eps = std::numeric_limits<double>::epsilon();
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  double c = b, fc = fb, d = b - a, e = d;
  for (int iter = 0; iter < 200; ++iter) {
    if ((fb > 0.0) == (fc > 0.0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol1 = 2.0 * eps * std::abs(b) + 0.5 * tol;
    const double xm = 0.5 * (c - b);
    if (std::abs(xm) <= tol1 || fb == 0.0) return b;
    if (std::abs(e) >= tol1 && std::abs(fa) > std::abs(fb)) {
      const double s = fb / fa;
      double p, q;
      if (a == c) {  // secant
        p = 2.0 * xm * s;
        q = 1.0 - s;
      } else {  // inverse quadratic interpolation
        const double qq = fa / fc, r = fb / fc;
        p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
        q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * xm * q - std::abs(tol1 * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = xm;
        e = d;
      }
    } else {
      d = xm;
      e = d;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol1 ? d : (xm > 0.0 ? tol1 : -tol1);
    fb = f(b);
  }
  return b;
}

inline bool crosses(double ga, double gb, EventDirection dir, bool& increasing) {
  const bool up = ga < 0.0 && gb >= 0.0;
  const bool down = ga > 0.0 && gb <= 0.0;
  increasing = up;
  switch (dir) {
    case EventDirection::Any:
      return up || down;
    case EventDirection::Increasing:
      return up;
    case EventDirection::Decreasing:
      return down;
  }
  return false;
}
}  // namespace detail

/// Propagates from t0 to t1 and locates every sign change of each event's g; stops at the
/// first terminal event (its occurrence is the last one recorded, and `final` holds the state
/// there). Events exactly at t0 are not reported.
/// @throws InputError if an event has no function, options are invalid, or as propagate().
template <class Model>
EventPropagationResult<Model> propagate_with_events(const Model& model, double t0,
                                                    const typename Model::State& x0, double t1,
                                                    const std::vector<Event<Model>>& events,
                                                    const IntegratorOptions& options = {},
                                                    bool with_stm = true,
                                                    const EventOptions& event_options = {}) {
  using State = typename Model::State;
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (!events[i].g) {
      throw InputError("propagate_with_events: events[" + std::to_string(i) + "] ('" +
                       events[i].name + "') has no function g");
    }
  }
  if (!(event_options.time_tol >= 0.0) || event_options.interior_checks < 0) {
    throw InputError("propagate_with_events: time_tol must be >= 0 and interior_checks >= 0, got " +
                     message_number(event_options.time_tol) + " and " +
                     std::to_string(event_options.interior_checks));
  }
  detail::check_times(t0, t1);
  detail::check_state(x0);
  const double dir = t1 >= t0 ? 1.0 : -1.0;
  const std::size_t ne = events.size();
  std::vector<double> g_prev(ne);
  for (std::size_t i = 0; i < ne; ++i) g_prev[i] = events[i].g(t0, x0);
  std::vector<double> g_cur(ne);
  EventPropagationResult<Model> out;
  out.occurrences.reserve(16);
  struct Found {
    int index;
    double t;
    bool increasing;
  };
  std::vector<Found> found;
  found.reserve(ne * static_cast<std::size_t>(event_options.interior_checks + 1) + 1);
  bool stop = false;
  State xs;
  typename Model::Jacobian phis;

  auto on_step = [&](const auto& integ) {
    const double ta_step = integ.t_previous();
    const double tb_step = integ.t_current();
    const double h = tb_step - ta_step;
    const double tol =
        std::max(event_options.time_tol, 4.0 * std::numeric_limits<double>::epsilon() *
                                             std::max(std::abs(tb_step), std::abs(h)));
    detail::unpack<Model>(integ.y_current(), xs, phis);
    for (std::size_t i = 0; i < ne; ++i) g_cur[i] = events[i].g(tb_step, xs);
    found.clear();
    const int nsub = event_options.interior_checks + 1;
    for (std::size_t i = 0; i < ne; ++i) {
      auto g_at = [&](double t) {
        State x;
        typename Model::Jacobian p;
        detail::unpack<Model>(integ.dense()(t), x, p);
        return events[i].g(t, x);
      };
      double ta = ta_step, ga = g_prev[i];
      for (int k = 1; k <= nsub; ++k) {
        const double tb = k == nsub ? tb_step : ta_step + h * (static_cast<double>(k) / nsub);
        const double gb = k == nsub ? g_cur[i] : g_at(tb);
        bool inc = false;
        if (detail::crosses(ga, gb, events[i].direction, inc)) {
          const double tr = detail::brent_root(g_at, ta, tb, ga, gb, tol);
          found.push_back(Found{static_cast<int>(i), tr, inc});
        }
        ta = tb;
        ga = gb;
      }
    }
    std::sort(found.begin(), found.end(),
              [&](const Found& a, const Found& b) { return (a.t - b.t) * dir < 0.0; });
    for (const Found& f : found) {
      EventOccurrence<Model> occ;
      occ.index = f.index;
      occ.t = f.t;
      occ.increasing = f.increasing;
      if (f.t == tb_step) {
        detail::unpack<Model>(integ.y_current(), occ.x, occ.stm);
      } else {
        detail::unpack<Model>(integ.dense()(f.t), occ.x, occ.stm);
      }
      out.occurrences.push_back(occ);
      if (events[static_cast<std::size_t>(f.index)].terminal) {
        stop = true;
        break;
      }
    }
    g_prev.swap(g_cur);
    return !stop;
  };
  double t_end = t1;
  out.final = detail::drive(model, t0, x0, t1, options, with_stm, on_step, &t_end);
  out.terminated = stop;
  if (stop) {
    const auto& last = out.occurrences.back();
    out.final.x = last.x;
    out.final.stm = last.stm;
    out.t_final = last.t;
  } else {
    out.t_final = t_end;
  }
  return out;
}

}  // namespace targetkit::propagation
