#pragma once
// Internal pieces of the OPBURN solver shared by multiburn_*.cpp (not installed API).
#include <string>
#include <vector>

#include "targetkit/optimal/linear_gravity_arc.hpp"
#include "targetkit/optimal/multiburn.hpp"

namespace targetkit::optimal::detail {

using Mat13 = MatN<13, 13>;

/// Thrust-arc gravity model.
enum class ArcModel { Omega, InverseSquare };

/// The problem in canonical units: length |R0|, time sqrt(|R0|^3/mu), mass m0, mu = 1.
struct Setup {
  int n = 0;  ///< burns
  double du = 1.0, tu = 1.0, mu_unit = 1.0;
  double thrust = 0.0;  ///< canonical
  double c = 0.0;       ///< exhaust velocity, canonical
  Vec6 x0 = Vec6::Zero(), xf = Vec6::Zero();
  double body_radius = 0.0;         ///< canonical
  std::vector<BurnEstimate> burns;  ///< times canonical
  std::vector<int> constrained_arcs;
  [[nodiscard]] int unknowns() const { return 2 * n + 7; }
};

Setup make_setup(const MultiburnProblem& problem);
/// Adds arcs 1 .. 2n-1 (burns and interior coasts) to the constrained set when asked.
void add_default_constraints(Setup& s, bool burns_and_interior);

struct ModelOptions {
  ArcModel model = ArcModel::Omega;
  int omega_segments = 1;
  double integration_tolerance = 1e-12;
};

/// One thrust arc: end state, Jacobians, and the thrust-arc gravity at its end (eq 43-44).
struct BurnArc {
  ArcState z;
  Mat13 dz_dz0;
  ArcState dz_dtau;
  Vec3 g_end = Vec3::Zero();  ///< G_b at the arc end
  MatN<3, 13> dg_dz0 = MatN<3, 13>::Zero();
  Vec3 dg_dtau = Vec3::Zero();
  Mat6 lambda_transition = Mat6::Identity();  ///< Psi (omega) or the costate block
};

BurnArc burn_arc(const Setup& s, const ModelOptions& m, const ArcState& z0, double tau,
                 bool partials);

/// One segment of length h of an omega burn (omega from |R| at the segment start, eq 24). With
/// `corrected` (segmented burns, beyond the paper) the closed-form arc is the middle of a
/// Strang splitting: half a kick of the difference between the inverse-square and the omega
/// field, the omega arc, half a kick again (velocity by g(R) + omega^2 R, primer rate by
/// (G(R) + omega^2 I) P), which makes the segmented burn converge to the inverse-square arc at
/// second order in h. Without it, the paper's closed form alone.
struct OmegaSegment {
  ArcState z;
  Mat13 dz_dz0;    ///< total, through omega(R0) as well
  ArcState dz_dh;  ///< at fixed z0
  double omega = 0.0;
};
OmegaSegment omega_segment(const Setup& s, const ArcState& z0, double h, bool corrected);

/// Result of one trajectory evaluation at alpha = (lambda(t0), t1..t2n+1).
struct Evaluation {
  VecX f;                        ///< the 2n+7 boundary conditions
  MatX F;                        ///< df/dalpha
  std::vector<ArcState> z;       ///< at t0 .. t2n+1
  std::vector<double> t;         ///< t0 .. t2n+1
  std::vector<Vec3> g_burn_end;  ///< G_b at each burn end
};

/// Evaluates the boundary conditions (and their Jacobian when `partials`).
/// Order of f: final state (6), H (1), |lambda|^2 - 1 (1), primer continuity (n-1), equal h (n).
/// @throws NumericalError / InputError when the trajectory cannot be computed.
Evaluation evaluate(const Setup& s, const ModelOptions& m, const VecX& alpha, bool partials);

/// Transversality h = P.G - Pdot.V with inverse-square G (eq 33 with Q = -Pdot), canonical.
double transversality(const ArcState& z);

/// Costate estimation (eqs 47-59, Figure 1): returns alpha (lambda(t0) normalized, times).
struct EstimateResult {
  VecX alpha;
  int iterations = 0;
  bool directions_met = false;
  double worst_angle_rad = 0.0;
  /// Final-coast durations (canonical): the one in alpha, and the one a failed first stage is
  /// restarted with (timed on the target orbit / zero, in the order the estimate suggests).
  double final_coast_primary = 0.0, final_coast_alternative = 0.0;
};
EstimateResult estimate_costate(const Setup& s, const MultiburnOptions& options);

/// Direction unit vector of a burn at state x (canonical, inertial).
Vec3 burn_direction(const BurnEstimate& b, const Vec6& x);

/// Validates a problem and its options (throws InputError naming the field).
void validate(const MultiburnProblem& p, const MultiburnOptions& o);

/// The stage chain costate estimate -> omega -> inverse square at the problem's thrust
/// (multiburn.cpp).
MultiburnResult solve_chain(const MultiburnProblem& problem, const MultiburnOptions& options);

/// Outcome of one stage's modified Newton/gradient iteration (multiburn_iteration.cpp).
struct LmOutcome {
  VecX alpha;
  SolveResult solve;
  double max_error = 0.0;
};
LmOutcome run_lm(const Setup& s, const ModelOptions& m, VecX alpha, const MultiburnOptions& o,
                 const std::string& stage_name);

/// Report of one stage at its solution (multiburn_report.cpp).
StageReport make_stage_report(Stage st, const Setup& s, const MultiburnProblem& p,
                              const Evaluation& ev, const VecX& alpha);
/// Fills the result from the final stage (result.stages.back()) and its evaluation: burns,
/// orbits, samples, negative coasts, minimum radius, maneuvers, final-state constraints and the
/// trajectory table (multiburn_report.cpp).
void assemble_result(const Setup& s, const MultiburnProblem& problem,
                     const MultiburnOptions& options, const ModelOptions& last_model,
                     const Evaluation& last_ev, MultiburnResult& result);

}  // namespace targetkit::optimal::detail
