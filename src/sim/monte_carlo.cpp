#include "targetkit/sim/monte_carlo.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <random>
#include <thread>
#include <type_traits>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"

namespace targetkit::sim {

namespace {

std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double unit(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

void check_half_width(double v, const char* name) {
  if (!std::isfinite(v) || v < 0.0) {
    throw InputError(fmt::format("dispersion {} must be finite and >= 0; received {}", name, v));
  }
}

struct Accumulator {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  double sum = 0.0;
  std::size_t n = 0;
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    sum += v;
    ++n;
  }
  [[nodiscard]] Statistic get() const {
    if (n == 0) return {};
    return {lo, sum / static_cast<double>(n), hi};
  }
};

}  // namespace

void Dispersions::validate() const {
  check_half_width(range_north_m, "range_north_m");
  check_half_width(range_east_m, "range_east_m");
  check_half_width(altitude_m, "altitude_m");
  check_half_width(speed_mps, "speed_mps");
  check_half_width(flight_path_deg, "flight_path_deg");
  check_half_width(azimuth_deg, "azimuth_deg");
}

void MonteCarloOptions::validate() const {
  dispersions.validate();
  if (runs < 1 || runs > 100000000) {
    throw InputError(fmt::format("runs must be in [1, 100000000]; received {}", runs));
  }
  if (threads > 1024) {
    throw InputError(fmt::format("threads must be in [0, 1024]; received {}", threads));
  }
  if (!std::isfinite(position_tolerance_m) || !(position_tolerance_m > 0.0)) {
    throw InputError(fmt::format("position_tolerance_m must be finite and > 0; received {}",
                                 position_tolerance_m));
  }
  if (!std::isfinite(velocity_tolerance_mps) || !(velocity_tolerance_mps > 0.0)) {
    throw InputError(fmt::format("velocity_tolerance_mps must be finite and > 0; received {}",
                                 velocity_tolerance_mps));
  }
  if (!std::isfinite(initial_mass_kg) || initial_mass_kg < 0.0) {
    throw InputError(
        fmt::format("initial_mass_kg must be finite and >= 0; received {}", initial_mass_kg));
  }
  if (!std::isfinite(isp_s) || isp_s < 0.0) {
    throw InputError(fmt::format("isp_s must be finite and >= 0; received {}", isp_s));
  }
  if (!std::isfinite(progress_interval_s) || !(progress_interval_s > 0.0)) {
    throw InputError(fmt::format("progress_interval_s must be finite and > 0; received {}",
                                 progress_interval_s));
  }
}

ApproachState dispersed_state(const ApproachState& mean, const Dispersions& d, std::uint64_t seed,
                              std::uint64_t index) {
  std::mt19937_64 gen(splitmix64(seed + 0x9E3779B97F4A7C15ULL * (index + 1)));
  auto draw = [&](double m, double w) { return m + w * (2.0 * unit(gen) - 1.0); };
  ApproachState s;
  s.range_north_m = draw(mean.range_north_m, d.range_north_m);
  s.range_east_m = draw(mean.range_east_m, d.range_east_m);
  s.altitude_m = draw(mean.altitude_m, d.altitude_m);
  s.speed_mps = draw(mean.speed_mps, d.speed_mps);
  s.flight_path_deg = draw(mean.flight_path_deg, d.flight_path_deg);
  s.azimuth_deg = draw(mean.azimuth_deg, d.azimuth_deg);
  return s;
}

double propellant_kg(double j, double m0, double isp) {
  if (!(m0 > 0.0) || !(isp > 0.0)) return 0.0;
  return m0 * (1.0 - std::exp(-j / (isp * constants::kG0)));
}

MonteCarloSummary summarize(const std::vector<MonteCarloRun>& runs, const MonteCarloOptions& o) {
  MonteCarloSummary s;
  s.runs = runs.size();
  s.position_tolerance_m = o.position_tolerance_m;
  s.velocity_tolerance_mps = o.velocity_tolerance_mps;
  Accumulator range, north, east, alt, rate, hs, pe, ve, tof, pi, prop;
  for (const auto& r : runs) {
    const LandingOutcome& out = r.outcome;
    s.guidance_failures += static_cast<std::size_t>(out.guidance_failures);
    if (out.redesignated) ++s.redesignated;
    if (out.predicted_below_surface) ++s.predicted_below_surface;
    if (!out.completed()) continue;
    ++s.completed;
    const FinalErrors& e = out.final;
    if (e.position_error_m <= o.position_tolerance_m &&
        e.velocity_error_mps <= o.velocity_tolerance_mps) {
      ++s.within_tolerance;
    }
    range.add(e.range_m);
    north.add(e.north_m);
    east.add(e.east_m);
    alt.add(e.altitude_m);
    rate.add(e.altitude_rate_mps);
    hs.add(e.horizontal_speed_mps);
    pe.add(e.position_error_m);
    ve.add(e.velocity_error_mps);
    tof.add(out.time_of_flight_s);
    pi.add(out.performance_index_mps);
    prop.add(propellant_kg(out.performance_index_mps, o.initial_mass_kg, o.isp_s));
  }
  s.range_m = range.get();
  s.north_m = north.get();
  s.east_m = east.get();
  s.altitude_m = alt.get();
  s.altitude_rate_mps = rate.get();
  s.horizontal_speed_mps = hs.get();
  s.position_error_m = pe.get();
  s.velocity_error_mps = ve.get();
  s.time_of_flight_s = tof.get();
  s.performance_index_mps = pi.get();
  s.propellant_kg = prop.get();
  return s;
}

namespace {

// One field after another, native byte order: the ranks of a job run the same binary.
class Packer {
 public:
  explicit Packer(std::string& out) : out_(out) {}
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out_.append(b, sizeof(T));
  }

 private:
  std::string& out_;
};

class Unpacker {
 public:
  explicit Unpacker(const std::string& in) : in_(in) {}
  template <typename T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    if (pos_ + sizeof(T) > in_.size()) throw Error("unpack_runs: truncated run record");
    T v;
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  [[nodiscard]] bool done() const { return pos_ == in_.size(); }

 private:
  const std::string& in_;
  std::size_t pos_ = 0;
};

// A field added to these structs must be added to pack_runs / unpack_runs: the sizes below
// make the build say so.
static_assert(sizeof(ApproachState) == 6 * sizeof(double));
static_assert(sizeof(FinalErrors) == 8 * sizeof(double));
static_assert(sizeof(LandingOutcome) == 208);  // 15 fields, the Vec6 16-byte aligned

}  // namespace

std::string pack_runs(const std::vector<MonteCarloRun>& runs) {
  std::string out;
  out.reserve(runs.size() * 256);
  Packer p(out);
  for (const auto& r : runs) {
    p.put(r.index);
    const ApproachState& a = r.initial;
    for (double v : {a.range_north_m, a.range_east_m, a.altitude_m, a.speed_mps, a.flight_path_deg,
                     a.azimuth_deg}) {
      p.put(v);
    }
    const LandingOutcome& o = r.outcome;
    p.put(o.status);
    p.put(o.failure_reason);
    p.put(o.time_of_flight_s);
    p.put(o.performance_index_mps);
    const FinalErrors& e = o.final;
    for (double v : {e.range_m, e.north_m, e.east_m, e.altitude_m, e.altitude_rate_mps,
                     e.horizontal_speed_mps, e.position_error_m, e.velocity_error_mps}) {
      p.put(v);
    }
    for (int k = 0; k < 6; ++k) p.put(o.final_topocentric[k]);
    p.put(o.final_latitude_deg);
    p.put(o.final_longitude_deg);
    p.put(o.redesignated);
    p.put(o.redesignation_time_s);
    p.put(o.guidance_calls);
    p.put(o.guidance_failures);
    p.put(o.predicted_below_surface);
    p.put(o.first_time_to_go_s);
    p.put(o.steps);
  }
  return out;
}

std::vector<MonteCarloRun> unpack_runs(const std::string& bytes) {
  std::vector<MonteCarloRun> runs;
  Unpacker u(bytes);
  while (!u.done()) {
    MonteCarloRun r;
    r.index = u.get<std::uint64_t>();
    ApproachState& a = r.initial;
    for (double* v : {&a.range_north_m, &a.range_east_m, &a.altitude_m, &a.speed_mps,
                      &a.flight_path_deg, &a.azimuth_deg}) {
      *v = u.get<double>();
    }
    LandingOutcome& o = r.outcome;
    o.status = u.get<LandingStatus>();
    o.failure_reason = u.get<descent::InfeasibleReason>();
    o.time_of_flight_s = u.get<double>();
    o.performance_index_mps = u.get<double>();
    FinalErrors& e = o.final;
    for (double* v : {&e.range_m, &e.north_m, &e.east_m, &e.altitude_m, &e.altitude_rate_mps,
                      &e.horizontal_speed_mps, &e.position_error_m, &e.velocity_error_mps}) {
      *v = u.get<double>();
    }
    for (int k = 0; k < 6; ++k) o.final_topocentric[k] = u.get<double>();
    o.final_latitude_deg = u.get<double>();
    o.final_longitude_deg = u.get<double>();
    o.redesignated = u.get<bool>();
    o.redesignation_time_s = u.get<double>();
    o.guidance_calls = u.get<int>();
    o.guidance_failures = u.get<int>();
    o.predicted_below_surface = u.get<bool>();
    o.first_time_to_go_s = u.get<double>();
    o.steps = u.get<int>();
    runs.push_back(r);
  }
  return runs;
}

MonteCarloResult run_monte_carlo(const LandingConfig& config_in, const GuidanceLaw& guidance,
                                 const MonteCarloOptions& o) {
  o.validate();
  LandingConfig config = config_in;
  config.sample_interval_s = 0.0;
  config.validate();
  (void)initial_fixed_state(config, config.initial);  // reject a bad mean state up front

  const ProcessGroup& group = o.processes ? *o.processes : single_process();
  // This rank's share: runs rank, rank + size, ... (the same split whatever the threads).
  const std::vector<std::size_t> mine = group.owned(o.runs);
  const std::size_t n_mine = mine.size();

  MonteCarloResult res;
  res.ranks = group.size();
  std::vector<MonteCarloRun> local(n_mine);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  unsigned n_threads =
      o.threads ? o.threads : std::max(1u, cores / static_cast<unsigned>(group.local_size()));
  n_threads =
      static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(n_threads, n_mine)));
  res.threads_used = n_threads;

  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&]() {
    while (!stop.load(std::memory_order_relaxed)) {
      const std::size_t k = next.fetch_add(1, std::memory_order_relaxed);
      if (k >= n_mine) return;
      try {
        const std::size_t i = mine[k];
        MonteCarloRun& run = local[k];
        run.index = i;
        run.initial = dispersed_state(config.initial, o.dispersions, o.seed, i);
        run.outcome = simulate_landing(config, run.initial, guidance).outcome;
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
      done.fetch_add(1, std::memory_order_release);
    }
  };

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  pool.reserve(n_threads);
  for (unsigned k = 0; k < n_threads; ++k) pool.emplace_back(worker);
  const auto interval = std::chrono::duration<double>(o.progress_interval_s);
  // Poll until done, reporting progress from this thread.
  auto last_report = t0;
  while (done.load(std::memory_order_acquire) < n_mine && !stop.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const auto now = std::chrono::steady_clock::now();
    if (o.progress && now - last_report >= interval) {
      last_report = now;
      o.progress(done.load(), n_mine);
    }
  }
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  if (o.progress) o.progress(n_mine, n_mine);

  if (group.size() == 1) {
    res.runs = std::move(local);
  } else {
    res.runs.resize(o.runs);
    std::vector<bool> seen(o.runs, false);
    for (const std::string& part : group.all_gather(pack_runs(local))) {
      for (MonteCarloRun& r : unpack_runs(part)) {
        if (r.index >= o.runs || seen[r.index]) {
          throw Error(fmt::format("Monte Carlo gather: run {} out of range or twice", r.index));
        }
        seen[r.index] = true;
        res.runs[r.index] = r;
      }
    }
    if (std::find(seen.begin(), seen.end(), false) != seen.end()) {
      throw Error("Monte Carlo gather: a run is missing");
    }
  }
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.summary = summarize(res.runs, o);
  return res;
}

}  // namespace targetkit::sim
