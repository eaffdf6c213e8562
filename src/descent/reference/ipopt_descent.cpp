#include "targetkit/descent/reference/ipopt_descent.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>

namespace targetkit::descent::reference {

namespace {

constexpr double kInf = 2e19;

/// The Hermite-Simpson transcription: sizes, values, sparse derivatives.
struct Transcription {
  const DescentProblem& p;
  IpoptDescentOptions o;
  int N;       // segments
  int points;  // 2N + 1
  int n;       // variables
  int m;       // constraints
  Transcription(const DescentProblem& prob, const IpoptDescentOptions& opt)
      : p(prob), o(opt), N(opt.segments), points(2 * opt.segments + 1) {
    n = 10 * points + 1;
    m = 12 * N + points;
  }
  [[nodiscard]] int var(int pt, int field) const { return 10 * pt + field; }
  [[nodiscard]] int tau_index() const { return 10 * points; }
  [[nodiscard]] Vec3 vec(const double* x, int pt, int field) const {
    return {x[var(pt, field)], x[var(pt, field + 1)], x[var(pt, field + 2)]};
  }
  [[nodiscard]] double weight(int pt) const {  // Simpson weight of a point (sum over segments)
    if (pt % 2 == 1) return 4.0;
    return (pt == 0 || pt == points - 1) ? 1.0 : 2.0;
  }

  void bounds(double* xl, double* xu, double* gl, double* gu) const {
    for (int i = 0; i < n; ++i) {
      xl[i] = -kInf;
      xu[i] = kInf;
    }
    const double smin = o.constant_accel ? p.accel.max : p.accel.min;
    for (int pt = 0; pt < points; ++pt) {
      xl[var(pt, 9)] = smin;
      xu[var(pt, 9)] = p.accel.max;
    }
    for (int i = 0; i < 3; ++i) {
      xl[var(0, i)] = xu[var(0, i)] = p.position[i];
      xl[var(0, 3 + i)] = xu[var(0, 3 + i)] = p.velocity[i];
      if (p.sigma.position[i])
        xl[var(points - 1, i)] = xu[var(points - 1, i)] = p.target_position[i];
      if (p.sigma.velocity[i]) {
        xl[var(points - 1, 3 + i)] = xu[var(points - 1, 3 + i)] = p.target_velocity[i];
      }
    }
    xl[tau_index()] = 1e-3;
    xu[tau_index()] = 1e5;
    for (int r = 0; r < 12 * N; ++r) gl[r] = gu[r] = 0.0;
    for (int r = 12 * N; r < m; ++r) {
      gl[r] = -kInf;
      gu[r] = 0.0;
    }
  }

  void start(double* x) const {
    double tau = o.initial_tau;
    const double dr = (p.target_position - p.position).norm();
    if (!(tau > 0.0)) {
      // the larger of a cruise-time and a braking-time estimate
      tau = std::max({10.0, 2.0 * dr / std::max(1.0, p.velocity.norm() + p.target_velocity.norm()),
                      (p.target_velocity - p.velocity).norm() / (0.8 * p.accel.max)});
    }
    const Vec3 u = (p.target_velocity - p.velocity) / tau - p.gravity;
    for (int pt = 0; pt < points; ++pt) {
      const double f = static_cast<double>(pt) / (points - 1);
      const Vec3 r = p.position + f * (p.target_position - p.position);
      const Vec3 v = p.velocity + f * (p.target_velocity - p.velocity);
      for (int i = 0; i < 3; ++i) {
        x[var(pt, i)] = r[i];
        x[var(pt, 3 + i)] = v[i];
        x[var(pt, 6 + i)] = u[i];
      }
      x[var(pt, 9)] = p.accel.max;
    }
    x[tau_index()] = tau;
  }

  [[nodiscard]] double objective(const double* x) const {
    double s = 0.0;
    for (int pt = 0; pt < points; ++pt) s += weight(pt) * x[var(pt, 9)];
    return x[tau_index()] / (6.0 * N) * s;
  }
  void gradient(const double* x, double* g) const {
    for (int i = 0; i < n; ++i) g[i] = 0.0;
    double s = 0.0;
    const double c = 1.0 / (6.0 * N);
    for (int pt = 0; pt < points; ++pt) {
      s += weight(pt) * x[var(pt, 9)];
      g[var(pt, 9)] = c * x[tau_index()] * weight(pt);
    }
    g[tau_index()] = c * s;
  }

  void constraints(const double* x, double* g) const {
    const double tau = x[tau_index()], h = tau / N;
    for (int k = 0; k < N; ++k) {
      const int p0 = 2 * k, pm = 2 * k + 1, p1 = 2 * k + 2;
      const Vec3 r0 = vec(x, p0, 0), rm = vec(x, pm, 0), r1 = vec(x, p1, 0);
      const Vec3 v0 = vec(x, p0, 3), vm = vec(x, pm, 3), v1 = vec(x, p1, 3);
      const Vec3 u0 = vec(x, p0, 6), um = vec(x, pm, 6), u1 = vec(x, p1, 6);
      const Vec3 sp = r1 - r0 - h / 6.0 * (v0 + 4.0 * vm + v1);
      const Vec3 sv = v1 - v0 - h / 6.0 * (u0 + 4.0 * um + u1 + 6.0 * p.gravity);
      const Vec3 ip = rm - 0.5 * (r0 + r1) - h / 8.0 * (v0 - v1);
      const Vec3 iv = vm - 0.5 * (v0 + v1) - h / 8.0 * (u0 - u1);
      for (int i = 0; i < 3; ++i) {
        g[12 * k + i] = sp[i];
        g[12 * k + 3 + i] = sv[i];
        g[12 * k + 6 + i] = ip[i];
        g[12 * k + 9 + i] = iv[i];
      }
    }
    for (int pt = 0; pt < points; ++pt) {
      const double s = x[var(pt, 9)];
      g[12 * N + pt] = vec(x, pt, 6).squaredNorm() - s * s;
    }
  }

  [[nodiscard]] int jac_nnz() const { return 72 * N + 4 * points; }
  /// Structure (x == nullptr) or values of the constraint Jacobian.
  void jacobian(const double* x, int* rows, int* cols, double* vals) const {
    int e = 0;
    const int T = tau_index();
    const double tau = x ? x[T] : 0.0, h = tau / N, c = 1.0 / (6.0 * N), d = 1.0 / (8.0 * N);
    // NOLINTNEXTLINE(bugprone-easily-swappable-parameters): a sparse triplet's (row, col, value)
    auto put = [&](int r, int col, double v) {
      if (rows) {
        rows[e] = r;
        cols[e] = col;
      }
      if (vals) vals[e] = v;
      ++e;
    };
    for (int k = 0; k < N; ++k) {
      const int p0 = 2 * k, pm = 2 * k + 1, p1 = 2 * k + 2;
      for (int i = 0; i < 3; ++i) {
        auto xv = [&](int pt, int f) { return x ? x[var(pt, f + i)] : 0.0; };
        const int R = 12 * k;
        put(R + i, var(p1, i), 1.0);
        put(R + i, var(p0, i), -1.0);
        put(R + i, var(p0, 3 + i), -h / 6.0);
        put(R + i, var(pm, 3 + i), -4.0 * h / 6.0);
        put(R + i, var(p1, 3 + i), -h / 6.0);
        put(R + i, T, -c * (xv(p0, 3) + 4.0 * xv(pm, 3) + xv(p1, 3)));
        put(R + 3 + i, var(p1, 3 + i), 1.0);
        put(R + 3 + i, var(p0, 3 + i), -1.0);
        put(R + 3 + i, var(p0, 6 + i), -h / 6.0);
        put(R + 3 + i, var(pm, 6 + i), -4.0 * h / 6.0);
        put(R + 3 + i, var(p1, 6 + i), -h / 6.0);
        put(R + 3 + i, T, -c * (xv(p0, 6) + 4.0 * xv(pm, 6) + xv(p1, 6) + 6.0 * p.gravity[i]));
        put(R + 6 + i, var(pm, i), 1.0);
        put(R + 6 + i, var(p0, i), -0.5);
        put(R + 6 + i, var(p1, i), -0.5);
        put(R + 6 + i, var(p0, 3 + i), -h / 8.0);
        put(R + 6 + i, var(p1, 3 + i), h / 8.0);
        put(R + 6 + i, T, -d * (xv(p0, 3) - xv(p1, 3)));
        put(R + 9 + i, var(pm, 3 + i), 1.0);
        put(R + 9 + i, var(p0, 3 + i), -0.5);
        put(R + 9 + i, var(p1, 3 + i), -0.5);
        put(R + 9 + i, var(p0, 6 + i), -h / 8.0);
        put(R + 9 + i, var(p1, 6 + i), h / 8.0);
        put(R + 9 + i, T, -d * (xv(p0, 6) - xv(p1, 6)));
      }
    }
    for (int pt = 0; pt < points; ++pt) {
      for (int j = 0; j < 3; ++j)
        put(12 * N + pt, var(pt, 6 + j), x ? 2.0 * x[var(pt, 6 + j)] : 0.0);
      put(12 * N + pt, var(pt, 9), x ? -2.0 * x[var(pt, 9)] : 0.0);
    }
  }

  [[nodiscard]] int hess_nnz() const { return 11 * points; }
  /// Lower-triangle structure (rows >= cols) or values of the Lagrangian Hessian.
  void hessian(double objf, const double* lambda, int* rows, int* cols, double* vals) const {
    const int T = tau_index();
    if (rows) {
      int e = 0;
      for (int pt = 0; pt < points; ++pt) {
        for (int j = 0; j < 3; ++j) {
          rows[e] = cols[e] = var(pt, 6 + j);
          ++e;
        }
        rows[e] = cols[e] = var(pt, 9);
        ++e;
        for (int j = 0; j < 3; ++j) {
          rows[e] = T;
          cols[e] = var(pt, 3 + j);
          ++e;
        }
        for (int j = 0; j < 3; ++j) {
          rows[e] = T;
          cols[e] = var(pt, 6 + j);
          ++e;
        }
        rows[e] = T;
        cols[e] = var(pt, 9);
        ++e;
      }
    }
    if (!vals) return;
    for (int i = 0; i < hess_nnz(); ++i) vals[i] = 0.0;
    const double c = 1.0 / (6.0 * N), d = 1.0 / (8.0 * N);
    auto at = [&](int pt, int slot) -> double& { return vals[11 * pt + slot]; };
    for (int pt = 0; pt < points; ++pt) {
      const double mu = lambda[12 * N + pt];
      for (int j = 0; j < 3; ++j) at(pt, j) += 2.0 * mu;
      at(pt, 3) += -2.0 * mu;
      at(pt, 10) += objf * c * weight(pt);
    }
    for (int k = 0; k < N; ++k) {
      const int p0 = 2 * k, pm = 2 * k + 1, p1 = 2 * k + 2;
      for (int i = 0; i < 3; ++i) {
        const double lsp = lambda[12 * k + i], lsv = lambda[12 * k + 3 + i],
                     lip = lambda[12 * k + 6 + i], liv = lambda[12 * k + 9 + i];
        // (tau, v): Simpson position and interpolation position defects
        at(p0, 4 + i) += -c * lsp - d * lip;
        at(pm, 4 + i) += -4.0 * c * lsp;
        at(p1, 4 + i) += -c * lsp + d * lip;
        // (tau, u): Simpson velocity and interpolation velocity defects
        at(p0, 7 + i) += -c * lsv - d * liv;
        at(pm, 7 + i) += -4.0 * c * lsv;
        at(p1, 7 + i) += -c * lsv + d * liv;
      }
    }
  }
};

class DescentNlp : public Ipopt::TNLP {
 public:
  DescentNlp(const Transcription& tr, IpoptDescentResult& out) : tr_(tr), out_(out) {}
  // NOLINTNEXTLINE(bugprone-easily-swappable-parameters): Ipopt::TNLP's signature
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = tr_.n;
    m = tr_.m;
    nnz_jac = tr_.jac_nnz();
    nnz_h = tr_.hess_nnz();
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    tr_.bounds(xl, xu, gl, gu);
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) tr_.start(x);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = tr_.objective(x);
    return true;
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    tr_.gradient(x, g);
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    tr_.constraints(x, g);
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* vals) override {
    if (vals == nullptr) {
      tr_.jacobian(nullptr, rows, cols, nullptr);
    } else {
      tr_.jacobian(x, nullptr, nullptr, vals);
    }
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number objf, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* vals) override {
    if (vals == nullptr) {
      tr_.hessian(0.0, nullptr, rows, cols, nullptr);
    } else {
      tr_.hessian(objf, lambda, nullptr, nullptr, vals);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    out_.ipopt_status = static_cast<int>(status);
    out_.converged = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
    out_.tau = x[tr_.tau_index()];
    const int P = tr_.points;
    out_.t.resize(P);
    out_.position.resize(P);
    out_.velocity.resize(P);
    out_.thrust_accel.resize(P);
    double s = 0.0;
    for (int pt = 0; pt < P; ++pt) {
      out_.t[pt] = out_.tau * pt / (P - 1);
      out_.position[pt] = tr_.vec(x, pt, 0);
      out_.velocity[pt] = tr_.vec(x, pt, 3);
      out_.thrust_accel[pt] = tr_.vec(x, pt, 6);
      s += tr_.weight(pt) * out_.thrust_accel[pt].norm();
    }
    out_.performance_index = out_.tau / (6.0 * tr_.N) * s;
  }

 private:
  const Transcription& tr_;
  IpoptDescentResult& out_;
};

}  // namespace

namespace {
IpoptDescentResult solve_once(const DescentProblem& problem, const IpoptDescentOptions& options);
}  // namespace

IpoptDescentResult solve_ipopt(const DescentProblem& problem, const IpoptDescentOptions& options) {
  validate(problem, options.constant_accel);
  IpoptDescentResult out = solve_once(problem, options);
  if (!out.converged) {
    IpoptDescentOptions o2 = options;
    const Transcription tr(problem, options);
    std::vector<double> x0(tr.n);
    tr.start(x0.data());
    o2.initial_tau = 1.5 * x0[tr.tau_index()];
    IpoptDescentResult second = solve_once(problem, o2);
    second.iterations += out.iterations;
    if (second.converged) return second;
  }
  return out;
}

namespace {

IpoptDescentResult solve_once(const DescentProblem& problem, const IpoptDescentOptions& options) {
  IpoptDescentResult out;
  const Transcription tr(problem, options);
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new DescentNlp(tr, out);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", options.tol);
  app->Options()->SetIntegerValue("max_iter", options.max_iter);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  if (options.max_cpu_time_s > 0.0) {
    app->Options()->SetNumericValue("max_cpu_time", options.max_cpu_time_s);
  }
  // No options file: an ipopt.opt in the working directory would silently change the solve.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return out;
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(nlp);
  out.iterations = Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
  out.converged =
      out.converged && (st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level);
  return out;
}

}  // namespace

int transcription_variable_count(const IpoptDescentOptions& options) {
  return 10 * (2 * options.segments + 1) + 1;
}

std::vector<double> transcription_constraints(const DescentProblem& problem,
                                              const IpoptDescentOptions& options,
                                              const std::vector<double>& x) {
  const Transcription tr(problem, options);
  std::vector<double> g(tr.m);
  tr.constraints(x.data(), g.data());
  return g;
}

std::vector<std::vector<double>> transcription_jacobian(const DescentProblem& problem,
                                                        const IpoptDescentOptions& options,
                                                        const std::vector<double>& x) {
  const Transcription tr(problem, options);
  std::vector<int> r(tr.jac_nnz()), c(tr.jac_nnz());
  std::vector<double> v(tr.jac_nnz());
  tr.jacobian(nullptr, r.data(), c.data(), nullptr);
  tr.jacobian(x.data(), nullptr, nullptr, v.data());
  std::vector<std::vector<double>> J(tr.m, std::vector<double>(tr.n, 0.0));
  for (int e = 0; e < tr.jac_nnz(); ++e) J[r[e]][c[e]] += v[e];
  return J;
}

std::vector<std::vector<double>> transcription_hessian(const DescentProblem& problem,
                                                       const IpoptDescentOptions& options,
                                                       const std::vector<double>& /*x*/,
                                                       double obj_factor,
                                                       const std::vector<double>& lambda) {
  const Transcription tr(problem, options);
  std::vector<int> r(tr.hess_nnz()), c(tr.hess_nnz());
  std::vector<double> v(tr.hess_nnz());
  tr.hessian(0.0, nullptr, r.data(), c.data(), nullptr);
  tr.hessian(obj_factor, lambda.data(), nullptr, nullptr, v.data());
  std::vector<std::vector<double>> H(tr.n, std::vector<double>(tr.n, 0.0));
  for (int e = 0; e < tr.hess_nnz(); ++e) {
    H[r[e]][c[e]] += v[e];
    if (r[e] != c[e]) H[c[e]][r[e]] += v[e];
  }
  return H;
}

double transcription_objective(const DescentProblem& problem, const IpoptDescentOptions& options,
                               const std::vector<double>& x, std::vector<double>* grad) {
  const Transcription tr(problem, options);
  if (grad) {
    grad->assign(tr.n, 0.0);
    tr.gradient(x.data(), grad->data());
  }
  return tr.objective(x.data());
}

}  // namespace targetkit::descent::reference
