// CCSDS OEM writer and reader (io/oem.hpp): round trip to the last written digit, the
// independent keyword checker (oem_checker.hpp) on what the writer produces, segment splitting at
// maneuvers, and errors naming the line for malformed input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "oem_checker.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/core/frames.hpp"
#include "targetkit/core/state_history.hpp"
#include "targetkit/io/oem.hpp"

namespace targetkit::io {
namespace {

// A circular low Earth orbit sampled every 60 s (mu of the Earth, r = 7000 km): states that
// are not round numbers in km, in two segments split by a 10 m/s impulse.
StateHistory sample_history() {
  const double mu = 3.986004418e14, r = 7.0e6, n = std::sqrt(mu / (r * r * r));
  StateHistory h;
  h.comments = {"test history"};
  const Epoch t0 = parse_epoch("2024-04-04T15:30:00.125 TDB");
  for (int seg = 0; seg < 2; ++seg) {
    StateSegment s;
    s.object_name = "TEST";
    s.object_id = "2024-000A";
    s.comments = {seg ? "after the burn" : "before the burn"};
    for (int i = 0; i <= 30; ++i) {
      const double t = (seg * 30 + i) * 60.0 + 1.0 / 3.0;
      const double v = std::sqrt(mu / r) + (seg ? 10.0 : 0.0);
      Vec6 x;
      x << r * std::cos(n * t), r * std::sin(n * t), 1234.5678901, -v * std::sin(n * t),
          v * std::cos(n * t), 0.1;
      s.samples.push_back({t0 + t, x});
    }
    h.segments.push_back(s);
  }
  return h;
}

TEST(Oem, RoundTripToTheLastWrittenDigit) {
  const StateHistory h = sample_history();
  const std::string text = format_oem(h, "2026-01-01T00:00:00");
  const StateHistory back = parse_oem(text, "round-trip");
  ASSERT_EQ(back.segments.size(), 2u);
  EXPECT_EQ(back.originator, "TARGETKIT");
  EXPECT_EQ(back.comments, h.comments);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& a = h.segments[k];
    const auto& b = back.segments[k];
    EXPECT_EQ(b.object_name, "TEST");
    EXPECT_EQ(b.object_id, "2024-000A");
    EXPECT_EQ(b.center_name, "EARTH");
    EXPECT_EQ(b.ref_frame, "ICRF");
    EXPECT_EQ(b.time_scale, TimeScale::TDB);
    EXPECT_EQ(b.comments, a.comments);
    ASSERT_EQ(b.samples.size(), a.samples.size());
    for (std::size_t i = 0; i < a.samples.size(); ++i) {
      // Epochs to the microsecond written (half a unit of the last digit, plus the double
      // resolution of TDB seconds near 7.6e8 s).
      EXPECT_NEAR(b.samples[i].epoch - a.samples[i].epoch, 0.0, 0.5e-6 + 2e-7);
      for (int c = 0; c < 6; ++c) {
        const double km = a.samples[i].state[c] / 1000.0;
        const double ulp_written =
            std::pow(10.0, std::floor(std::log10(std::abs(km))) - (kOemSignificantDigits - 1));
        // Half a unit of the last written digit, plus the rounding of km <-> m in doubles.
        const double m = a.samples[i].state[c];
        EXPECT_NEAR(
            b.samples[i].state[c], m,
            500.0 * ulp_written + 4.0 * std::numeric_limits<double>::epsilon() * std::abs(m))
            << "segment " << k << " sample " << i << " component " << c;
      }
    }
  }
  // Writing what was read gives the same text.
  EXPECT_EQ(format_oem(back, "2026-01-01T00:00:00"), text);
}

TEST(Oem, WrittenFilePassesTheKeywordChecker) {
  const std::string text = format_oem(sample_history());
  const auto problems = oem_check::check(text);
  EXPECT_TRUE(problems.empty()) << problems.front();
  // The checker is able to fail: metres instead of km, a missing keyword, epochs out of order.
  std::string metres = text;
  const auto p = metres.find("\n2024-04-04T15:30:00.458333 ");
  ASSERT_NE(p, std::string::npos);
  metres.insert(metres.find(' ', p + 1) + 1, "9");  // first X of segment 1: 9x km
  EXPECT_FALSE(oem_check::check(metres).empty());
  std::string missing = text;
  missing.erase(missing.find("OBJECT_ID"),
                missing.find('\n', missing.find("OBJECT_ID")) - missing.find("OBJECT_ID") + 1);
  EXPECT_FALSE(oem_check::check(missing).empty());
}

TEST(Oem, MeasuredStartAndStopAndUseableTimes) {
  StateHistory h = sample_history();
  h.segments[0].useable_start = h.segments[0].samples[1].epoch;
  h.segments[0].useable_stop = h.segments[0].samples[29].epoch;
  const std::string text = format_oem(h);
  EXPECT_NE(text.find("START_TIME = 2024-04-04T15:30:00.458333\n"), std::string::npos) << text;
  EXPECT_NE(text.find("USEABLE_START_TIME = 2024-04-04T15:31:00.458333\n"), std::string::npos);
  EXPECT_NE(text.find("STOP_TIME = 2024-04-04T16:00:00.458333\n"), std::string::npos);
  const auto back = parse_oem(text);
  ASSERT_TRUE(back.segments[0].useable_start.has_value());
  EXPECT_NEAR(*back.segments[0].useable_start - h.segments[0].samples[1].epoch, 0.0, 1e-6);
}

TEST(Oem, WriterRejectsEpochsThatDoNotIncrease) {
  StateHistory h = sample_history();
  std::swap(h.segments[1].samples[3], h.segments[1].samples[4]);
  try {
    (void)format_oem(h);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("segment 2: epochs must increase, sample 4"),
              std::string::npos)
        << e.what();
  }
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_oem(text, "bad.oem");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

TEST(Oem, MalformedInputNamesTheLine) {
  const std::string good = format_oem(sample_history(), "2026-01-01T00:00:00");
  // Line numbers of the written layout: 1 version, 2 comment, 3 date, 4 originator, 5 blank,
  // 6 META_START, 7 OBJECT_NAME, 8 OBJECT_ID, 9 CENTER_NAME, 10 REF_FRAME, 11 TIME_SYSTEM,
  // 12 START_TIME, 13 STOP_TIME, 14 META_STOP, 15 blank, 16 comment, 17.. data.
  EXPECT_EQ(error_of(replace(good, "CCSDS_OEM_VERS = 2.0", "CCSDS_OPM_VERS = 2.0")),
            "bad.oem:1: expected CCSDS_OEM_VERS = ..., got 'CCSDS_OPM_VERS = 2.0'");
  EXPECT_EQ(error_of(replace(good, "OBJECT_ID = 2024-000A\n", "")),
            "bad.oem:8: expected OBJECT_ID = ..., got 'CENTER_NAME = EARTH'");
  EXPECT_EQ(error_of(replace(good, "TIME_SYSTEM = TDB", "TIME_SYSTEM = GMST")),
            "bad.oem:11: TIME_SYSTEM 'GMST' is not supported (UTC, TAI, TT or TDB)");
  EXPECT_EQ(
      error_of(replace(good, "\n2024-04-04T15:31:00.458333 ", "\n2024-04-04T15:31:0.458333 ")),
      "bad.oem:18: epoch '2024-04-04T15:31:0.458333' is not valid (time of day); expected "
      "YYYY-MM-DDThh:mm:ss[.fff] or YYYY-DDDThh:mm:ss[.fff]");
  EXPECT_EQ(
      error_of(replace(good, "\n2024-04-04T15:31:00.458333 ", "\n2024-04-04T15:30:00.458333 ")),
      "bad.oem:18: epoch 2024-04-04T15:30:00.458333 does not increase within the segment");
  std::string no_num = good;
  const auto first = no_num.find("\n2024-04-04T15:30:00.458333 ");
  ASSERT_NE(first, std::string::npos);
  const auto eol = no_num.find('\n', first + 1);
  no_num.replace(no_num.rfind(' ', eol) + 1, eol - no_num.rfind(' ', eol) - 1, "1.2345x");
  EXPECT_EQ(error_of(no_num), "bad.oem:17: Z_DOT [km/s] '1.2345x' is not a finite number");
  EXPECT_EQ(error_of(replace(good, "META_STOP\n\nCOMMENT before", "\nCOMMENT before")),
            "bad.oem:15: expected META_STOP, got 'COMMENT before the burn'");
  EXPECT_EQ(error_of(replace(good, "STOP_TIME = 2024-04-04T16:00:00.458333\n",
                             "STOP_TIME = 2024-04-04T16:00:00.458333\nREF_FRAME = ICRF\n")),
            "bad.oem:14: keyword REF_FRAME is not allowed here (expected META_STOP; META keywords "
            "go in the order of CCSDS 502.0-B-3 table 5-3)");
}

TEST(Oem, ReaderAcceptsDayOfYearEpochsAndUtc) {
  const std::string text =
      "CCSDS_OEM_VERS = 2.0\nCREATION_DATE = 2026-001T00:00:00\nORIGINATOR = X\n"
      "META_START\nOBJECT_NAME = A\nOBJECT_ID = B\nCENTER_NAME = EARTH\nREF_FRAME = EME2000\n"
      "TIME_SYSTEM = UTC\nSTART_TIME = 2024-095T15:30:00\nSTOP_TIME = 2024-095T15:31:00\n"
      "META_STOP\n2024-095T15:30:00 7000 0 0 0 7.5 0\n2024-04-04T15:31:00.000 7000 450 0 0 7.5 "
      "0\n";
  const auto h = parse_oem(text);
  ASSERT_EQ(h.segments.size(), 1u);
  EXPECT_EQ(h.segments[0].ref_frame, "EME2000");
  // Day 95 of the leap year 2024 is April 4; UTC 15:30:00 is TDB 15:31:09.18... (37 s + 32.184 s).
  EXPECT_NEAR(h.segments[0].samples[0].epoch - parse_epoch("2024-04-04T15:30:00 UTC"), 0.0, 1e-6);
  EXPECT_NEAR(h.segments[0].samples[1].epoch - h.segments[0].samples[0].epoch, 60.0, 1e-6);
  EXPECT_DOUBLE_EQ(h.segments[0].samples[0].state[0], 7.0e6);
}

TEST(StateHistorySplit, SplitsAtRepeatedEpochsAndBreaks) {
  auto at = [](double t) { return StateSample{Epoch::from_tdb_seconds(t), Vec6::Constant(t)}; };
  // 0 10 20 | 20 30 (repeated epoch 20) ; burn boundary at 30 -> 30 in both runs; a break at 45
  // between 40 and 50; an impulse at 60 -> 60 ends its run and does not start the next.
  const std::vector<StateSample> s = {at(0),  at(10), at(20), at(20), at(30),
                                      at(40), at(50), at(60), at(70), at(80)};
  const auto runs =
      split_increasing(s, {Epoch::from_tdb_seconds(30.0), Epoch::from_tdb_seconds(45.0)},
                       {Epoch::from_tdb_seconds(60.0)});
  ASSERT_EQ(runs.size(), 5u);
  EXPECT_EQ(runs[0].size(), 3u);  // 0 10 20
  EXPECT_EQ(runs[1].size(), 2u);  // 20 30
  EXPECT_EQ(runs[2].size(), 2u);  // 30 40
  EXPECT_EQ(runs[3].size(), 2u);  // 50 60
  EXPECT_EQ(runs[4].size(), 2u);  // 70 80
  EXPECT_EQ(runs[2].front().epoch.tdb_seconds(), 30.0);
  EXPECT_EQ(runs[4].front().epoch.tdb_seconds(), 70.0);
  // A trajectory whose time decreases is rejected, naming the sample.
  try {
    (void)split_increasing({at(0), at(10), at(5)}, {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the epoch decreases at sample 2 (5.000000 s TDB after "
                                         "10.000000 s)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Cr3bpPrimaryInertial, EarthCentredStateOfTheMoonIsACircle) {
  // The second primary at rest at (1 - mu, 0, 0) is, Earth-centred, at distance L moving at
  // L/T on a circle; after a quarter period (t = pi/2) it lies along the rotating y axis.
  const Cr3bpSystem sys{0.0121505856, 384400e3, 375190.0};
  Vec6 moon;
  moon << 1.0 - sys.mu, 0, 0, 0, 0, 0;
  const Vec6 x0 = cr3bp_rotating_to_primary_inertial(moon, 0.0, sys, 1);
  EXPECT_NEAR(x0[0], sys.length_m, 1e-6);
  EXPECT_NEAR(x0[4], sys.length_m / sys.time_s, 1e-9);
  const Vec6 xq = cr3bp_rotating_to_primary_inertial(moon, M_PI / 2, sys, 1);
  EXPECT_NEAR(xq[0], 0.0, 1e-3);
  EXPECT_NEAR(xq[1], sys.length_m, 1e-6);
  EXPECT_NEAR(xq[3], -sys.length_m / sys.time_s, 1e-9);
  // Moon-centred: the Moon itself is at the origin.
  EXPECT_LT(cr3bp_rotating_to_primary_inertial(moon, 1.0, sys, 2).norm(), 1e-9);
  // Axes: a rotation by the given matrix.
  Mat3 a;
  a << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_NEAR(cr3bp_rotating_to_primary_inertial(moon, 0.0, sys, 1, a)[1], sys.length_m, 1e-6);
  EXPECT_THROW((void)cr3bp_rotating_to_primary_inertial(moon, 0.0, sys, 3), InputError);
}

}  // namespace
}  // namespace targetkit::io
