// Patch points from a CSV file (io/patch_point_file.hpp): the rows as written, and an error
// naming the line and the column for each way a file can be wrong.
#include <gtest/gtest.h>

#include <string>

#include "targetkit/core/error.hpp"
#include "targetkit/io/patch_point_file.hpp"

using targetkit::InputError;
using targetkit::io::parse_patch_point_csv;
using targetkit::io::read_patch_point_csv;

namespace {

std::string error_of(const std::string& text, bool nd = false) {
  try {
    (void)parse_patch_point_csv(text, "g.csv", nd);
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

constexpr const char* kHeader = "name,t_s,x_km,y_km,z_km,vx_kmps,vy_kmps,vz_kmps\n";

}  // namespace

TEST(PatchPointFile, ReadsRowsInAnyColumnOrder) {
  const std::string text =
      "# a comment\n"
      "\n"
      "t_s, name, x_km,y_km,z_km,vx_kmps,vy_kmps,vz_kmps,maneuver,vx_out_kmps,vy_out_kmps,"
      "vz_out_kmps\n"
      "0, A, 7000, 0, 0, 0, 7.5, 0, 0, , , \n"
      "1200.5, B, 1.5e3, -2, 3, -7.25, 1, 0.5, 1, -9, 1.5, 0.25\n";
  const auto rows = parse_patch_point_csv(text, "g.csv", false);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].name, "A");
  EXPECT_EQ(rows[0].line, 4);
  EXPECT_FALSE(rows[0].maneuver);
  EXPECT_FALSE(rows[0].velocity_out.has_value());
  EXPECT_EQ(rows[1].name, "B");
  EXPECT_DOUBLE_EQ(rows[1].t, 1200.5);
  EXPECT_DOUBLE_EQ(rows[1].position[0], 1500.0);
  EXPECT_DOUBLE_EQ(rows[1].position[1], -2.0);
  EXPECT_DOUBLE_EQ(rows[1].velocity[2], 0.5);
  EXPECT_TRUE(rows[1].maneuver);
  ASSERT_TRUE(rows[1].velocity_out.has_value());
  EXPECT_DOUBLE_EQ((*rows[1].velocity_out)[0], -9.0);
  EXPECT_DOUBLE_EQ((*rows[1].velocity_out)[2], 0.25);
}

TEST(PatchPointFile, NondimensionalColumns) {
  const auto rows = parse_patch_point_csv(
      "t_nd,x_nd,y_nd,z_nd,vx_nd,vy_nd,vz_nd\n0,0.8,0,0,0,0.1,0\n0.5,0.81,0.02,0,0.01,0.1,0\n",
      "g.csv", true);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(rows[0].name.empty());
  EXPECT_DOUBLE_EQ(rows[1].position[1], 0.02);
  EXPECT_EQ(error_of(kHeader, true).substr(0, 33), "g.csv:1: unknown column 't_s' (th")
      << "name is a column of both forms; t_s is not one of the nondimensional form";
  EXPECT_NE(error_of("t_s,x_km,y_km,z_km,vx_kmps,vy_kmps,vz_kmps\n", true)
                .find("g.csv:1: unknown column 't_s'"),
            std::string::npos);
}

TEST(PatchPointFile, ErrorsNameTheLineAndTheColumn) {
  const std::string ok = "A,0,1,2,3,4,5,6\n";
  const std::string h = kHeader;
  EXPECT_EQ(error_of(h + "P,0,1,2,3,4,5,x6\n" + ok),
            "g.csv:2: column 'vz_kmps': expected a finite number, found 'x6'");
  EXPECT_EQ(error_of(h + "P,0,1,2,3,4,5,nan\n" + ok),
            "g.csv:2: column 'vz_kmps': expected a finite number, found 'nan'");
  EXPECT_EQ(error_of(h + "P,0,1,2,3,4,5,\n" + ok),
            "g.csv:2: column 'vz_kmps': expected a finite number, found ''");
  EXPECT_EQ(error_of(h + "P,0,1,2,3,4,5\n"), "g.csv:2: 7 cells where the header has 8");
  EXPECT_EQ(error_of(h + "P,10,1,2,3,4,5,6\nQ,10,1,2,3,4,5,6\n"),
            "g.csv:3: time 10 does not increase (the previous row, line 2, is at 10)");
  EXPECT_EQ(error_of("name,t_s,x_km,y_km,z_km,vx_kmps,vy_kmps\nP,0,1,2,3,4,5\n"),
            "g.csv:1: column 'vz_kmps' is missing");
  EXPECT_EQ(error_of("name,t_s,x_km,x_km,y_km,z_km,vx_kmps,vy_kmps,vz_kmps\n"),
            "g.csv:1: column 'x_km' appears twice");
  EXPECT_EQ(error_of("t_s,x_m,y_km,z_km,vx_kmps,vy_kmps,vz_kmps\n").substr(0, 33),
            "g.csv:1: unknown column 'x_m' (th");
  EXPECT_EQ(error_of(h.substr(0, h.size() - 1) + ",vx_out_kmps\n"),
            "g.csv:1: give all three outgoing-velocity columns or none");
  EXPECT_EQ(
      error_of("name,t_s,x_km,y_km,z_km,vx_kmps,vy_kmps,vz_kmps,maneuver\nP,0,1,2,3,4,5,6,yes\n"),
      "g.csv:2: column 'maneuver': expected 0/1 or true/false, found 'yes'");
  EXPECT_EQ(error_of("name,t_s,x_km,y_km,z_km,vx_kmps,vy_kmps,vz_kmps,vx_out_kmps,vy_out_kmps,"
                     "vz_out_kmps\nP,0,1,2,3,4,5,6,1,1,1\n" +
                     ok),
            "g.csv:2: an outgoing velocity is given but the row is not a maneuver (maneuver 1, or "
            "leave the outgoing-velocity cells empty)");
  EXPECT_EQ(error_of("name,t_s,x_km,y_km,z_km,vx_kmps,vy_kmps,vz_kmps,vx_out_kmps,vy_out_kmps,"
                     "vz_out_kmps,maneuver\nP,0,1,2,3,4,5,6,1,,1,1\n" +
                     ok),
            "g.csv:2: give all three outgoing-velocity cells of the row or leave all three empty");
  EXPECT_EQ(error_of(h + ok), "g.csv: 1 patch point(s); give at least two");
  EXPECT_EQ(error_of("# only a comment\n"), "g.csv: no header row");
}

TEST(PatchPointFile, RefusesWhatIsNotARegularFile) {
  auto err = [](const std::string& path) {
    try {
      (void)read_patch_point_csv(path, false);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(err("/nonexistent/g.csv"), "/nonexistent/g.csv: the patch-point file does not exist");
  EXPECT_EQ(err("/tmp"), "/tmp: the patch-point file is not a regular file");
  const auto rows = read_patch_point_csv(
      std::string(TK_SOURCE_DIR) + "/scenarios/data/leo-geo-hohmann-sketch.csv", false);
  EXPECT_EQ(rows.size(), 7u);
}

// What the writer renders reads back to the same doubles, names and flags.
TEST(PatchPointFile, WrittenFileReadsBackToTheSameNumbers) {
  std::vector<targetkit::io::PatchPointRow> rows(3);
  rows[0].name = "P0";
  rows[0].t = 0.1;
  rows[0].position = targetkit::Vec3(1.0 / 3.0, -2e-17, 6378.137);
  rows[0].velocity = targetkit::Vec3(7.7251234567890123, 0.0, -1e300);
  rows[1].name = "burn";
  rows[1].t = 1234.5678901234567;
  rows[1].maneuver = true;
  rows[1].velocity_out = targetkit::Vec3(-9.9828190000000001, 1.84286, 3.0e-5);
  rows[2].name = "end";
  rows[2].t = 86400.000000000015;
  rows[2].position = targetkit::Vec3(42164.0, 0.5, -0.25);
  for (const bool nd : {false, true}) {
    const std::string text = targetkit::io::format_patch_point_csv(rows, nd, {"a comment"});
    const auto back = parse_patch_point_csv(text, "w.csv", nd);
    ASSERT_EQ(back.size(), rows.size()) << text;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      EXPECT_EQ(back[i].name, rows[i].name);
      EXPECT_EQ(back[i].t, rows[i].t);
      EXPECT_EQ(back[i].maneuver, rows[i].maneuver);
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(back[i].position[k], rows[i].position[k]);
        EXPECT_EQ(back[i].velocity[k], rows[i].velocity[k]);
      }
      EXPECT_EQ(back[i].velocity_out.has_value(), rows[i].velocity_out.has_value());
      if (rows[i].velocity_out)
        for (int k = 0; k < 3; ++k)
          EXPECT_EQ((*back[i].velocity_out)[k], (*rows[i].velocity_out)[k]);
    }
  }
}

// Burn columns: a thrust arc with throttle angles and a split arc with a direction read as
// written; an incomplete burn, or burn cells without an engine, are errors naming the line.
TEST(PatchPointFile, BurnColumns) {
  const std::string h =
      "name,t_nd,x_nd,y_nd,z_nd,vx_nd,vy_nd,vz_nd,burn_engine,burn_duration_nd,burn_whole_arc,"
      "burn_gamma_rad,burn_alpha_rad,burn_beta_rad,burn_ux,burn_uy,burn_uz,burn_axes,"
      "burn_velocity_design\n";
  const std::string coast = "C,2,1,0,0,0,1,0,,,,,,,,,,,\n";
  const auto rows = parse_patch_point_csv(h +
                                              "A,0,1,0,0,0,1,0,electric,,1,0.4,-2.5,0,,,,model,1\n"
                                              "B,1,1,0,0,0,1,0,main,0.25,0,,,,1,0,0,,\n" +
                                              coast,
                                          "b.csv", true);
  ASSERT_EQ(rows.size(), 3u);
  ASSERT_TRUE(rows[0].burn.has_value());
  EXPECT_EQ(rows[0].burn->engine, "electric");
  EXPECT_TRUE(rows[0].burn->whole_arc);
  EXPECT_FALSE(rows[0].burn->duration.has_value());
  ASSERT_TRUE(rows[0].burn->angles.has_value());
  EXPECT_DOUBLE_EQ((*rows[0].burn->angles)[1], -2.5);
  EXPECT_EQ(rows[0].burn->axes, "model");
  EXPECT_TRUE(rows[0].burn->velocity_design);
  ASSERT_TRUE(rows[1].burn.has_value());
  EXPECT_DOUBLE_EQ(*rows[1].burn->duration, 0.25);
  ASSERT_TRUE(rows[1].burn->direction.has_value());
  EXPECT_FALSE(rows[1].burn->angles.has_value());
  EXPECT_FALSE(rows[2].burn.has_value());
  EXPECT_EQ(error_of(h + "A,0,1,0,0,0,1,0,e,,1,,,,,,,,\n" + coast, true),
            "g.csv:2: a burn needs either the three burn angles or the three direction cells");
  EXPECT_EQ(error_of(h + "A,0,1,0,0,0,1,0,e,0.5,1,0.4,0,0,,,,,\n" + coast, true),
            "g.csv:2: a burn needs a duration (burn_duration_nd) or burn_whole_arc 1, not both");
  EXPECT_EQ(error_of(h + "A,0,1,0,0,0,1,0,e,-0.5,0,0.4,0,0,,,,,\n" + coast, true),
            "g.csv:2: column 'burn_duration_nd': the burn duration must be > 0, found -0.5");
  EXPECT_EQ(error_of(h + "A,0,1,0,0,0,1,0,e,,1,0.4,0,,,,,,\n" + coast, true),
            "g.csv:2: give all three burn angle cells of the row or leave all three empty");
  EXPECT_EQ(error_of(h + "A,0,1,0,0,0,1,0,,0.5,,,,,,,,,\n" + coast, true),
            "g.csv:2: burn cells are given but burn_engine is empty");
  // Written and read back with the burns.
  const std::string text = targetkit::io::format_patch_point_csv(rows, true);
  const auto back = parse_patch_point_csv(text, "w.csv", true);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].burn->engine, "electric");
  EXPECT_EQ(*back[0].burn->angles, *rows[0].burn->angles);
  EXPECT_EQ(*back[1].burn->direction, *rows[1].burn->direction);
  EXPECT_EQ(*back[1].burn->duration, *rows[1].burn->duration);
  EXPECT_FALSE(back[2].burn.has_value());
}

// Patch points from an OEM state history (issue 12): segments that meet at one epoch with two
// velocities are one maneuver row; `count` keeps the first, the last and every maneuver; a
// wrong centre or non-inertial axes are named.
TEST(OemPatchPoints, SegmentsMeetingAtOneEpochAreAManeuver) {
  using targetkit::Epoch;
  using targetkit::StateHistory;
  using targetkit::StateSegment;
  const Epoch t0 = Epoch::from_tdb_seconds(1000.0);
  StateHistory h;
  StateSegment a, b;
  for (int i = 0; i <= 10; ++i) {
    targetkit::Vec6 x;
    x << 7000e3 + i, 0.0, 0.0, 0.0, 7500.0, 0.0;
    a.samples.push_back({Epoch::from_tdb_seconds(1000.0 + 60.0 * i), x});
  }
  b = a;
  b.samples.clear();
  for (int i = 10; i <= 20; ++i) {
    targetkit::Vec6 x;
    x << 7000e3 + i, 0.0, 0.0, 0.0, 7600.0, 0.0;
    if (i == 10) x[0] = 7000e3 + 10;  // same position at the boundary
    b.samples.push_back({Epoch::from_tdb_seconds(1000.0 + 60.0 * i), x});
  }
  h.segments = {a, b};
  const auto all = targetkit::io::oem_patch_point_rows(h, "earth", t0, 0, "x.oem");
  ASSERT_EQ(all.size(), 21u);
  int maneuvers = 0;
  for (const auto& r : all) maneuvers += r.maneuver;
  EXPECT_EQ(maneuvers, 1);
  EXPECT_TRUE(all[10].maneuver);
  EXPECT_DOUBLE_EQ(all[10].t, 600.0);
  EXPECT_DOUBLE_EQ(all[10].velocity.y(), 7.5);  // km/s, before
  ASSERT_TRUE(all[10].velocity_out);
  EXPECT_DOUBLE_EQ(all[10].velocity_out->y(), 7.6);  // after
  EXPECT_DOUBLE_EQ(all[3].position.x(), 7000.003);   // km
  const auto few = targetkit::io::oem_patch_point_rows(h, "EARTH", t0, 4, "x.oem");
  ASSERT_EQ(few.size(), 5u);  // 4 evenly by sample (0, 7, 13, 20) and the maneuver (10)
  EXPECT_DOUBLE_EQ(few.front().t, 0.0);
  EXPECT_DOUBLE_EQ(few.back().t, 1200.0);
  EXPECT_TRUE(few[2].maneuver);
  const auto fails_with = [&](const StateHistory& bad, const char* center, const char* what) {
    try {
      (void)targetkit::io::oem_patch_point_rows(bad, center, t0, 0, "x.oem");
      ADD_FAILURE() << "accepted: " << what;
    } catch (const targetkit::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fails_with(h, "moon", "centred on EARTH");
  StateHistory itrf = h;
  itrf.segments[1].ref_frame = "ITRF";
  fails_with(itrf, "earth", "REF_FRAME ITRF");
  // A gap between the segments (trajectory.oem's impulses): the last state before it is the
  // maneuver, with the next segment's first velocity as the v⁺ guess.
  StateHistory gap = h;
  gap.segments[1].samples.erase(gap.segments[1].samples.begin());
  const auto g = targetkit::io::oem_patch_point_rows(gap, "earth", t0, 0, "x.oem");
  ASSERT_EQ(g.size(), 21u);
  EXPECT_TRUE(g[10].maneuver);
  ASSERT_TRUE(g[10].velocity_out);
  EXPECT_DOUBLE_EQ(g[10].velocity_out->y(), 7.6);
  EXPECT_DOUBLE_EQ(g[11].t, 660.0);
  StateHistory apart = h;
  apart.segments[1].samples[0].state[0] += 5000.0;
  fails_with(apart, "earth", "km apart");
}
