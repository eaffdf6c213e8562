#pragma once
// Optimality certificate of a converged OPBURN solution, by a path independent of the solver's
// boundary conditions (NASA TN D-7882 eqs 32, 34): the switching function S, rebuilt with the
// mass multiplier integrated along the samples, is zero at every switch, positive on burns and
// negative on interior coasts, and H is constant (zero) along the trajectory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "targetkit/optimal/multiburn.hpp"

namespace opburn_cases {

inline void expect_optimality_certificate(const targetkit::optimal::MultiburnResult& r,
                                          double switch_tolerance, double h_tolerance) {
  ASSERT_FALSE(r.samples.empty());
  const auto& t = r.switch_times_s;
  double hmax = 0.0;
  for (const auto& s : r.samples) {
    hmax = std::max(hmax, std::abs(s.hamiltonian));
    bool at_switch = false;
    for (std::size_t k = 1; k + 1 < t.size(); ++k) at_switch |= std::abs(s.t_s - t[k]) < 1e-6;
    if (at_switch) {
      EXPECT_NEAR(s.switching_function, 0.0, switch_tolerance) << "t = " << s.t_s;
    } else if (s.thrusting) {
      EXPECT_GT(s.switching_function, 0.0) << "burning at t = " << s.t_s;
    } else {
      // Interior coasts t2i..t2i+1 only: the initial and final coasts may run backwards in
      // time (a negative final coast overlaps the last burn) and carry no switching condition.
      for (std::size_t k = 2; k + 2 < t.size(); k += 2) {
        if (s.t_s > t[k] && s.t_s < t[k + 1]) {
          EXPECT_LT(s.switching_function, 0.0) << "coasting at t = " << s.t_s;
        }
      }
    }
  }
  EXPECT_LT(hmax, h_tolerance);
}

}  // namespace opburn_cases
