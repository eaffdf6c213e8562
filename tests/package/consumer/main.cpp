// Uses the installed library through find_package(targetkit): a Kepler orbit closes after one
// period (propagation), and a scenario text is read and validated (io, yaml-cpp).
#include <cmath>
#include <cstdio>

#include "targetkit/core/constants.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/io/scenario.hpp"
#include "targetkit/propagation/kepler.hpp"

int main() {
  using namespace targetkit;
  const double gm = constants::kGmEarth, r = 7000e3;
  const double v = std::sqrt(gm / r), period = 2.0 * constants::kPi * r / v;
  Vec6 x0;
  x0 << r, 0.0, 0.0, 0.0, v, 0.0;
  const Vec6 x1 = propagation::kepler_propagate(gm, x0, period);
  const auto loaded = io::load_scenario(io::ScenarioDocument::parse(
      "name: c\nproblem: periodic_orbit\nsystem: earth-moon\nfamily: dro\nx0_nd: 1.1\n",
      "consumer.yaml", {}));
  std::printf("kepler closes to %.3e m; scenario '%s' is a %s\n", (x1 - x0).head<3>().norm(),
              loaded.name.c_str(), loaded.kind.c_str());
  return (x1 - x0).head<3>().norm() < 1e-3 && loaded.kind == "periodic_orbit" ? 0 : 1;
}
