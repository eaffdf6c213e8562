#pragma once
/// @file Patch points read from (and written to) a CSV file (a guess exported by another tool or
/// written by hand), for the targeter's user-posed problems (`case: custom`, `patch_points.file`).
/// The format is in docs/methods-targeting.md, "Patch points from a file":
///
///     # comment lines start with '#'; blank lines are skipped
///     name,t_s,x_km,y_km,z_km,vx_kmps,vy_kmps,vz_kmps[,vx_out_kmps,vy_out_kmps,vz_out_kmps][,maneuver]
///     [,burn_engine,burn_duration_s,burn_whole_arc,burn_gamma_rad,burn_alpha_rad,burn_beta_rad,
///      burn_ux,burn_uy,burn_uz,burn_axes,burn_velocity_design]
///
/// or, for nondimensional models (the CR3BP), the same columns with the suffix `_nd`
/// (`t_nd`, `x_nd`, ..., `vx_out_nd`, `burn_duration_nd`). Columns may come in any order; only
/// the time, the position and the velocity are required. A row that is not a maneuver leaves its
/// outgoing-velocity cells empty; a row without a burn leaves its burn cells empty. Every value
/// is checked: a missing or unknown column, a cell that is not a finite number, a row with the
/// wrong number of cells, times that do not increase, an incomplete burn are errors naming the
/// file, the line and the column.
#include <optional>
#include <string>
#include <vector>

#include "targetkit/core/state_history.hpp"
#include "targetkit/core/types.hpp"

namespace targetkit::io {

/// A finite burn starting at a patch point (the inline `burn` keys of a custom problem).
struct BurnRow {
  std::string engine;              ///< an engine of the scenario's `engines` block
  std::optional<double> duration;  ///< split arc (empty for a thrust arc)
  bool whole_arc = false;          ///< thrust arc: the burn lasts to the next point
  std::optional<Vec3> angles;      ///< (γ, α, β) [rad], T = T_max sin²γ
  std::optional<Vec3> direction;   ///< or a constant direction u
  std::string axes;                ///< empty: the model's default axes
  bool velocity_design = false;    ///< Level I also varies v⁺
};

/// One row of the file, in the file's units (km, km/s, s; or nondimensional).
struct PatchPointRow {
  int line = 0;      ///< line number in the file (1-based)
  std::string name;  ///< empty when the file has no `name` column
  double t = 0.0;
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();      ///< incoming velocity v⁻ (and v⁺ unless given)
  std::optional<Vec3> velocity_out;  ///< v⁺ of a maneuver point
  bool maneuver = false;
  std::optional<BurnRow> burn;
};

/// Reads the file (a regular file of at most 64 MiB). `nondimensional` selects the `_nd`
/// column names. @throws InputError naming the file, line and column of what is wrong.
std::vector<PatchPointRow> read_patch_point_csv(const std::string& path, bool nondimensional);

/// The same from text already in memory (`display_name` stands for the file in messages).
std::vector<PatchPointRow> parse_patch_point_csv(const std::string& text,
                                                 const std::string& display_name,
                                                 bool nondimensional);

/// The file's text for `rows`: the state columns, the outgoing velocity and the maneuver flag,
/// and the burn columns when a row has a burn (`_nd` names when `nondimensional`), numbers with
/// 17 significant digits so that reading it back gives the same doubles; `comments` first,
/// each as a `#` line.
std::string format_patch_point_csv(const std::vector<PatchPointRow>& rows, bool nondimensional,
                                   const std::vector<std::string>& comments = {});

/// Writes that text to `path`. @throws Error if the file cannot be written.
void write_patch_point_csv(const std::string& path, const std::vector<PatchPointRow>& rows,
                           bool nondimensional, const std::vector<std::string>& comments = {});

/// Patch-point rows from an OEM's state history (io/oem.hpp): times in seconds from `t0`,
/// positions in km and velocities in km/s. Where one segment ends and the next starts at the same
/// epoch with another velocity, the two samples become one maneuver row (v⁻ from the first, v⁺
/// from the second); where the next starts later (trajectory.oem's impulsive maneuvers: the state
/// after the impulse is not written), the first segment's last sample is a maneuver row whose v⁺
/// guess is the next segment's first velocity. Same epoch and velocity (a burn boundary): one row.
/// `count` rows are taken evenly by sample (0: every sample), always with the first, the last and
/// every maneuver.
/// @throws InputError naming `source` when a segment's CENTER_NAME is not `center` (e.g.
/// "EARTH") or its REF_FRAME is not inertial (ICRF, EME2000, J2000, GCRF), or fewer than two rows
/// remain.
std::vector<PatchPointRow> oem_patch_point_rows(const StateHistory& history,
                                                const std::string& center, const Epoch& t0,
                                                int count, const std::string& source);

}  // namespace targetkit::io
