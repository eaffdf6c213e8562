#include "targetkit/sim/guidance.hpp"

namespace targetkit::sim {

GuidanceLaw constant_acceleration_guidance(const descent::ConstantAccelOptions& options) {
  return [options](const descent::DescentProblem& p) {
    const descent::GuidanceTarget target{p.target_position, p.target_velocity};
    return descent::descent_guidance(p.position, p.velocity, target, p.gravity, p.accel, options);
  };
}

GuidanceLaw bounded_acceleration_guidance() {
  return [](const descent::DescentProblem& p) {
    descent::DescentProblem q = p;
    q.surface_z = -1e300;  // the simulation watches the altitude itself
    descent::BoundedOptions o;
    o.surface_samples = 0;
    return descent::solve_bounded_acceleration(q, o);
  };
}

}  // namespace targetkit::sim
