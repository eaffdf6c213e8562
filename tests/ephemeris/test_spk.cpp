// JPL SPK kernels (ephemeris/spk.hpp, spk_writer.hpp): a kernel of type 2 (and type 3) segments
// fitted to the analytic ephemeris, read back by our reader to the fit accuracy, and by an
// independent reader (Debian python3-jplephem) to the same numbers; chaining through the
// Earth-Moon barycentre; the error for a missing file, a wrong format, an epoch outside the
// kernel, a body not in it; and, when a DE440 kernel is present (TARGETKIT_DE440S or
// tests/data/de440s.bsp), agreement with the analytic ephemeris at its stated accuracy.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>  // environ (declared with _GNU_SOURCE, which g++ and clang++ define)

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "de440s_published.hpp"
#include "derivative_check.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/ephemeris/factory.hpp"
#include "targetkit/ephemeris/spk.hpp"
#include "targetkit/ephemeris/spk_writer.hpp"

namespace targetkit {
namespace {

namespace fs = std::filesystem;

// 2024-03-19 .. 2024-04-18 TDB: covers the Orion scenarios (epoch 2024-04-04).
constexpr double kStart = 764121600.0;  // 2024-03-19T12:00:00 TDB (day 8844 of J2000)
constexpr double kEnd = kStart + 30.0 * 86400.0;

/// A DE-layout kernel of the analytic ephemeris (EMB wrt Sun, Earth and Moon wrt EMB).
std::string make_kernel(const std::string& name, int type = 2) {
  static const AnalyticEphemeris kEph;
  std::string path = (fs::temp_directory_path() / name).string();
  write_spk_from_ephemeris(path, kEph, kStart, kEnd, type);
  return path;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Spk, ReadsBackTheFitToItsAccuracy) {
  const std::string path = make_kernel("tk_spk_fit.bsp");
  const SpkEphemeris spk(path);
  ASSERT_EQ(spk.segments().size(), 3u);
  EXPECT_EQ(spk.segments()[2].target, naif::kMoon);
  EXPECT_EQ(spk.segments()[2].name, "MOON WRT EARTH-MOON BARYCENTER");
  EXPECT_EQ(spk.segments()[1].coefficients, 15);
  const AnalyticEphemeris eph;
  double moon_r = 0.0, moon_v = 0.0, sun_r = 0.0, moon_v_analytic = 0.0;
  for (double t = kStart + 1234.5; t < kEnd; t += 0.37 * 86400.0) {
    const Epoch e = Epoch::from_tdb_seconds(t);
    // Moon relative to Earth: Moon@EMB - Earth@EMB (two segments chained).
    const Vec6 m = spk.state(Body::Moon, Body::Earth, e);
    const Vec6 a = eph.state(Body::Moon, Body::Earth, e);
    moon_r = std::max(moon_r, (m.head<3>() - a.head<3>()).norm());
    // Type 2 velocity is the derivative of the fitted position: compare with a central
    // difference of the analytic positions (Moon98's own velocity omits ~3 mm/s).
    // (Per component, step 30 s; the worst component error in m/s is kept.)
    const auto analytic_position = [&](const Eigen::VectorXd& dt) {
      return Eigen::VectorXd(eph.state(Body::Moon, Body::Earth, e + dt[0]).head<3>());
    };
    targetkit::test_support::DerivativeCheckOptions o;
    o.step = 30.0;
    o.rel_tol = 0.0;
    o.abs_tol = 1e-5 / std::sqrt(3.0);
    const auto rep = targetkit::test_support::check_jacobian(
        analytic_position, Eigen::VectorXd::Zero(1), Eigen::MatrixXd(m.tail<3>()), o);
    moon_v = std::max(moon_v, rep.max_error * o.abs_tol);
    moon_v_analytic = std::max(moon_v_analytic, (m.tail<3>() - a.tail<3>()).norm());
    // Sun relative to Earth: through EMB and the Sun (three segments).
    const Vec6 s = spk.state(Body::Sun, Body::Earth, e);
    sun_r = std::max(sun_r, (s.head<3>() - eph.state(Body::Sun, Body::Earth, e).head<3>()).norm());
  }
  std::printf(
      "SPK fit vs analytic: Moon %.3g m, %.3g m/s (worst component, vs differenced positions), "
      "%.3g m/s "
      "(vs Moon98 velocity); Sun %.3g m\n",
      moon_r, moon_v, moon_v_analytic, sun_r);
  // Fit accuracy: degree 14 on 2-day intervals for the Moon, degree 12 on 8 days for the EMB.
  EXPECT_LT(moon_r, 1e-3) << "Moon position [m]";
  EXPECT_LT(moon_v, 1e-5 / std::sqrt(3.0))
      << "Moon velocity vs differenced positions [m/s], worst component";
  EXPECT_LT(moon_v_analytic, 5e-3) << "Moon velocity vs Moon98's velocity [m/s]";
  EXPECT_LT(sun_r, 0.05) << "Sun position [m] (Epv00 noise ~1 cm at 1 AU)";
  // Symmetry and identity.
  const Epoch e = Epoch::from_tdb_seconds(kStart + 5 * 86400.0);
  EXPECT_EQ(spk.state(Body::Earth, Body::Earth, e), Vec6::Zero());
  EXPECT_LT((spk.state(Body::Earth, Body::Moon, e) + spk.state(Body::Moon, Body::Earth, e)).norm(),
            1e-6);
  fs::remove(path);
}

TEST(Spk, TypeThreeSegmentsCarryTheirOwnVelocity) {
  const std::string path = make_kernel("tk_spk_type3.bsp", 3);
  const SpkEphemeris spk(path);
  EXPECT_EQ(spk.segments()[2].type, 3);
  const AnalyticEphemeris eph;
  double dv = 0.0, dr = 0.0;
  for (double t = kStart + 999.0; t < kEnd; t += 0.41 * 86400.0) {
    const Epoch e = Epoch::from_tdb_seconds(t);
    const Vec6 d = spk.state(Body::Moon, Body::Earth, e) - eph.state(Body::Moon, Body::Earth, e);
    dr = std::max(dr, d.head<3>().norm());
    dv = std::max(dv, d.tail<3>().norm());  // the fitted velocity is Moon98's own
  }
  EXPECT_LT(dr, 1e-3);
  EXPECT_LT(dv, 1e-6);
  fs::remove(path);
}

/// Runs the jplephem script with an argument vector (no shell); returns its stdout lines.
std::vector<std::string> run_jplephem(const std::string& kernel, const std::vector<double>& t) {
  const std::string py = "/usr/bin/python3";
  const std::string script = std::string(TK_SOURCE_DIR) + "/tests/ephemeris/spk_jplephem.py";
  // One output file per kernel and process: ctest runs the type 2 and type 3 cases at once.
  const std::string out = (fs::temp_directory_path() / (fs::path(kernel).stem().string() + "-" +
                                                        std::to_string(getpid()) + ".jplephem.txt"))
                              .string();
  std::vector<std::string> args = {py, script, kernel};
  for (double x : t) {
    std::ostringstream s;
    s.precision(17);
    s << x;
    args.push_back(s.str());
  }
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, py.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  EXPECT_EQ(err, 0) << "cannot start " << py;
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "jplephem failed (python3-jplephem installed? scripts/setup.sh)";
  std::ifstream in(out);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  fs::remove(out);
  fs::remove(out);
  return lines;
}

// One line of spk_jplephem.py's output: target, center, TDB seconds, state [km, km/s].
struct JplephemRow {
  int target = 0, center = 0;
  double t = 0.0;
  Vec6 state = Vec6::Zero();
};
JplephemRow parse_jplephem_row(const std::string& line) {
  std::istringstream in(line);
  JplephemRow r;
  in >> r.target >> r.center >> r.t;
  for (int c = 0; c < 6; ++c) in >> r.state[c];
  EXPECT_FALSE(in.fail()) << "not a jplephem row: " << line;
  return r;
}

void agree_with_jplephem(int type) {
  const std::string path = make_kernel("tk_spk_jpl" + std::to_string(type) + ".bsp", type);
  const SpkEphemeris spk(path);
  // Epochs whose day fraction is exact in binary (multiples of 1/64 day), so that jplephem's
  // two-part Julian date and our seconds name the same instant to the last bit.
  std::vector<double> epochs;
  for (double t = kStart; t <= kEnd; t += 109.0 * 1350.0) epochs.push_back(t);
  epochs.push_back(kEnd);  // the very end of the coverage
  const auto lines = run_jplephem(path, epochs);
  ASSERT_EQ(lines.size(), 3 * epochs.size());
  for (const auto& l : lines) {
    const JplephemRow row = parse_jplephem_row(l);
    const int target = row.target, center = row.center;
    const double t = row.t;
    const Vec6& ref = row.state;
    const Vec6 ours = spk.state_naif(target, center, t) / 1000.0;  // km, km/s
    for (int c = 0; c < 3; ++c) {
      // The same polynomial evaluated twice: equal to rounding (1e-14 of the magnitude).
      EXPECT_NEAR(ours[c], ref[c], 1e-14 * ref.head<3>().norm() + 1e-12) << l;
      EXPECT_NEAR(ours[c + 3], ref[c + 3], 1e-13 * ref.tail<3>().norm() + 1e-15) << l;
    }
  }
  fs::remove(path);
}

TEST(Spk, AnIndependentReaderGivesTheSameNumbersType2) { agree_with_jplephem(2); }
TEST(Spk, AnIndependentReaderGivesTheSameNumbersType3) { agree_with_jplephem(3); }

TEST(Spk, ClearErrors) {
  EXPECT_EQ(error_of([] { SpkEphemeris("/nonexistent/de440s.bsp"); }),
            "spk '/nonexistent/de440s.bsp': cannot be opened: No such file or directory");
  const std::string text = (fs::temp_directory_path() / "tk_not_spk.bsp").string();
  {
    std::ofstream f(text);
    for (int i = 0; i < 200; ++i) f << "this is a text file, not a kernel\n";
  }
  EXPECT_EQ(error_of([&] { SpkEphemeris{text}; }),
            "spk '" + text +
                "': not a JPL SPK kernel (the file starts with 'this is ', expected "
                "'DAF/SPK')");
  {
    std::ofstream f(text);
    f << "short";
  }
  EXPECT_EQ(error_of([&] { SpkEphemeris{text}; }),
            "spk '" + text +
                "': not a JPL SPK kernel (5 bytes, shorter than a DAF file record of "
                "1024 bytes)");
  fs::remove(text);
  const std::string path = make_kernel("tk_spk_errors.bsp");
  // Truncated: the last segment's data are cut off.
  const std::string cut = (fs::temp_directory_path() / "tk_spk_cut.bsp").string();
  fs::copy_file(path, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(path) / 2);
  EXPECT_NE(error_of([&] { SpkEphemeris{cut}; }).find("truncated or damaged"), std::string::npos);
  fs::remove(cut);
  const SpkEphemeris spk(path);
  EXPECT_EQ(error_of([&] { (void)spk.state_naif(naif::kMars, naif::kSun, kStart + 10.0); }),
            "spk '" + path +
                "': body mars (499) is not in the kernel (it holds 3 wrt 10, 399 wrt "
                "3, 301 wrt 3)");
  EXPECT_EQ(
      error_of(
          [&] { (void)spk.state(Body::Moon, Body::Earth, Epoch::from_tdb_seconds(kEnd + 1.0)); }),
      "spk '" + path +
          "': epoch 766713601.000 s TDB past J2000 is outside the kernel's "
          "coverage of moon (301), [764121600.000, 766713600.000] s (days 8844.000 to 8874.000 "
          "from J2000)");
  // Through the factory, as a scenario names it.
  EXPECT_NE(dynamic_cast<SpkEphemeris*>(make_ephemeris("spk:" + path).get()), nullptr);
  EXPECT_EQ(error_of([] { (void)make_ephemeris("spk:"); }),
            "ephemeris 'spk:': the kernel path is missing (expected spk:PATH)");
  fs::remove(path);
}

// A DE440 kernel, when one is present: our reader against jplephem on the real file, and the
// analytic ephemeris against DE440 at the accuracy docs/frames.md states for it.
TEST(Spk, De440WhenPresent) {
  std::string path;
  if (const char* env = std::getenv("TARGETKIT_DE440S")) path = env;
  if (path.empty()) path = std::string(TK_SOURCE_DIR) + "/tests/data/de440s.bsp";
  if (!fs::exists(path)) GTEST_SKIP() << "no DE440 kernel (set TARGETKIT_DE440S=PATH)";
  const SpkEphemeris spk(path);
  const AnalyticEphemeris eph;
  const std::vector<double> epochs = {0.0, 764121600.0, 1.0e9};
  for (double t : epochs) {
    const Epoch e = Epoch::from_tdb_seconds(t);
    const double dm =
        (spk.state(Body::Moon, Body::Earth, e) - eph.state(Body::Moon, Body::Earth, e))
            .head<3>()
            .norm();
    const double ds = (spk.state(Body::Sun, Body::Earth, e) - eph.state(Body::Sun, Body::Earth, e))
                          .head<3>()
                          .norm();
    EXPECT_LT(dm, 5e3) << "Moon98 vs DE440 at " << t << " s [m]";
    EXPECT_LT(ds, 5e4) << "Epv00 vs DE440 at " << t << " s [m]";
  }
  const auto lines = run_jplephem(path, epochs);
  ASSERT_FALSE(lines.empty());
  for (const auto& l : lines) {
    const JplephemRow row = parse_jplephem_row(l);
    const int target = row.target, center = row.center;
    const double t = row.t;
    const Vec6& ref = row.state;
    const Vec6 ours = spk.state_naif(target, center, t) / 1000.0;
    EXPECT_LT((ours.head<3>() - ref.head<3>()).norm(), 1e-14 * ref.head<3>().norm() + 1e-9) << l;
  }
}

// The published DE440s state (de440s_published.hpp: SPICE spkez on de440s.bsp) read back from a
// DE440s kernel when one is present: our reader gives SPICE's numbers to round-off.
TEST(Spk, PublishedDe440sStateWhenPresent) {
  std::string path;
  if (const char* env = std::getenv("TARGETKIT_DE440S")) path = env;
  if (path.empty()) path = std::string(TK_SOURCE_DIR) + "/tests/data/de440s.bsp";
  if (!fs::exists(path)) {
    GTEST_SKIP() << "no DE440s kernel (set TARGETKIT_DE440S=/path/de440s.bsp; the published "
                    "state is still checked against the analytic ephemeris in "
                    "AnalyticEphemeris.MoonAgainstPublishedDe440sState)";
  }
  namespace pub = de440s_published;
  const SpkEphemeris spk(path);
  const Vec6 ours = spk.state_naif(pub::kTarget, pub::kCenter, pub::kEt) / 1000.0;  // km, km/s
  const Vec6 ref = pub::emb_from_moon_km();
  EXPECT_LT((ours.head<3>() - ref.head<3>()).norm(), 1e-13 * ref.head<3>().norm() + 1e-9);
  EXPECT_LT((ours.tail<3>() - ref.tail<3>()).norm(), 1e-13 * ref.tail<3>().norm() + 1e-12);
  // The same through the body interface (Moon@EMB - Earth@EMB, two separately fitted segments),
  // scaled by EMRAT: equal to the fits' consistency, bounded here by 1 m.
  const Vec6 moon_earth = spk.state(Body::Moon, Body::Earth, Epoch::from_tdb_seconds(pub::kEt));
  EXPECT_LT((-pub::kEmrat / (1.0 + pub::kEmrat) * moon_earth / 1000.0 - ref).head<3>().norm(),
            1e-3);
}

}  // namespace
}  // namespace targetkit
