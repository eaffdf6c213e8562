#include "targetkit/sim/guidance.hpp"

namespace targetkit::sim {

GuidanceLaw constant_acceleration_guidance(const descent::ConstantAccelOptions& options,
                                           bool warm_start) {
  return [options, warm_start](const descent::DescentProblem& p, const GuidanceContext& ctx) {
    const descent::GuidanceTarget target{p.target_position, p.target_velocity};
    if (warm_start && ctx.previous != nullptr && ctx.previous->ok() &&
        ctx.previous->time_of_flight - ctx.since_previous_s > 0.0) {
      descent::ConstantAccelOptions o = options;
      o.warm_start = true;
      o.warm_c_v = ctx.previous->c_v;
      o.warm_c_r = ctx.previous->c_r;
      o.warm_time_of_flight = ctx.previous->time_of_flight - ctx.since_previous_s;
      return descent::descent_guidance(p.position, p.velocity, target, p.gravity, p.accel, o);
    }
    return descent::descent_guidance(p.position, p.velocity, target, p.gravity, p.accel, options);
  };
}

GuidanceLaw bounded_acceleration_guidance() {
  return [](const descent::DescentProblem& p, const GuidanceContext&) {
    descent::DescentProblem q = p;
    q.surface_z = -1e300;  // the simulation watches the altitude itself
    descent::BoundedOptions o;
    o.surface_samples = 0;
    return descent::solve_bounded_acceleration(q, o);
  };
}

}  // namespace targetkit::sim
