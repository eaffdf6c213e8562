#include <fmt/format.h>

#include <chrono>
#include <set>

#include "kinds.hpp"
#include "targetkit/core/frames.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/io/result_writer.hpp"

namespace targetkit::io {

const std::vector<KindHandler>& problem_kinds() {
  static const std::vector<KindHandler> kKinds = [] {
    std::vector<KindHandler> k;
    for (auto make : all_kind_factories()) k.push_back(make());
    return k;
  }();
  return kKinds;
}

void read_inertial_frame(const ScenarioNode& state) {
  if (!state.has("frame")) return;
  const std::string name = state.string("frame");
  try {
    if (parse_frame(name) == FrameId::Icrf) return;
  } catch (const InputError& e) {
    state.fail("frame", e.what());
  }
  state.fail("frame", fmt::format("expected an inertial frame (ICRF, J2000, EME2000, GCRF), found "
                                  "'{}'",
                                  name));
}

void require_outside_body(const ScenarioNode& state, std::string_view key, const Vec3& r_m,
                          Body body) {
  const double radius = body_data(body).radius;
  if (!(r_m.norm() > radius)) {
    state.fail(key, fmt::format("the position is {:.3f} km from the centre of the {}, on or "
                                "inside the body (radius {:.1f} km)",
                                r_m.norm() / 1000.0, to_string(body), radius / 1000.0));
  }
}

LoadedScenario load_scenario(ScenarioDocument doc, bool in_sweep) {
  LoadedScenario l{std::move(doc), {}, {}, {}, {}, {}};
  const auto root = l.doc.root();
  l.name = root.string("name");
  root.accept({"description"});
  if (in_sweep) root.accept({"sweep"});
  l.kind = root.string("problem");
  l.epoch = root.has("epoch") ? root.epoch("epoch") : Epoch::from_tdb_seconds(0.0);
  if (root.has("epoch") && (l.epoch.tdb_seconds() < kAnalyticEphemerisFirstTdbS ||
                            l.epoch.tdb_seconds() > kAnalyticEphemerisLastTdbS)) {
    l.warnings.push_back(fmt::format(
        "{}: epoch {} is outside 1950-2100, the span over which the analytic Sun and Moon "
        "ephemeris' accuracy is stated; Sun and Moon positions there are extrapolations",
        l.doc.file(), format_epoch(l.epoch, TimeScale::TDB, 0)));
  }
  const auto& handler = find_problem_kind(l.kind, root);
  l.run = handler.load(root, l.epoch);
  root.finish();
  return l;
}

SolvedScenario solve_scenario(LoadedScenario& l, const std::string& path,
                              const std::vector<std::string>& overrides, const RunContext& ctx) {
  SolvedScenario s;
  const auto t0 = std::chrono::steady_clock::now();
  s.out = l.run->solve(ctx);
  flag_unmet_constraints(s.out.result);  // a reported constraint not met is not a success
  s.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ResultMeta meta{
      l.name, path, l.kind, l.epoch, s.wall_time_s, overrides, sha256_hex(l.doc.text())};
  s.doc = result_to_json(s.out.result, meta, s.out.block);
  for (const auto& w : s.doc["warnings"]) s.warnings.push_back(w.get<std::string>());
  return s;
}

const KindHandler& find_problem_kind(const std::string& name, const ScenarioNode& root) {
  std::vector<std::string> names;
  for (const auto& k : problem_kinds()) {
    if (k.name == name) return k;
    names.push_back(k.name);
  }
  std::string best;
  std::size_t best_d = 1000;
  for (const auto& n : names) {
    const auto d = edit_distance(name, n);
    if (d < best_d) {
      best_d = d;
      best = n;
    }
  }
  std::string hint = best_d <= std::max<std::size_t>(2, name.size() / 3)
                         ? fmt::format(" (did you mean '{}'?)", best)
                         : std::string();
  root.fail("problem", fmt::format("unknown problem kind '{}': expected one of {}{}", name,
                                   fmt::join(names, ", "), hint));
}

}  // namespace targetkit::io
