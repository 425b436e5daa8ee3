#pragma once
/// @file footprint.hpp
/// The reachable footprint of a moving lander (docs/lander-3d.md, docs/library.md): r(phi),
/// the farthest soft landing along each bearing phi about the lander's ground point, solved
/// with the 3-D model (bearing_reach.hpp) on half the bearings and mirrored about the
/// horizontal velocity, and interpolated about the ellipse through the solves ahead, across and
/// behind: by default the piecewise cubic through each solved bearing's r and its slope dr/dphi,
/// which every solve gives from its multipliers (bearing_derivative; Contour::hermite), or the
/// periodic cubic spline through r alone (Contour::spline). Its error is checked by direct
/// solves between solved bearings. A lander with no horizontal velocity (at rest, or moving only
/// up or down) has the planar circle: one planar solve, no sweep.
#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lunarsite/contour.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/units.hpp"
#include "lunarsite/vehicle.hpp"

namespace lunarsite {

/// How the footprint interpolates between its solved bearings (docs/moving-lander.md).
enum class FootprintInterpolation {
  kHermite,  ///< r and dr/dphi at every solved bearing (Contour::hermite)
  kSpline,   ///< r only (Contour::spline)
};

const char* to_string(FootprintInterpolation i);

/// What the footprint's interpolation is about (docs/moving-lander.md, "The base"): it
/// interpolates r minus the base's r, then adds it back.
enum class FootprintBase {
  /// The ellipse through the solves ahead, across and behind, with its axis on the velocity: a
  /// lander's footprint is close to its reach at rest carried along by its velocity.
  kEllipse,
  /// The same ellipse as a factor: r / the ellipse's r is interpolated (Contour::hermite_ratio;
  /// with the spline, when a solve gives no slope, the ellipse).
  kEllipseRatio,
  /// A circle about the centre (r itself is interpolated): for footprints the ellipse does not
  /// fit, such as a teardrop whose ground point lies near its rear edge.
  kCircle,
};

const char* to_string(FootprintBase b);

struct FootprintOptions {
  /// Every solve's mesh, Ipopt and cancellation options; its time limit is the whole footprint's
  /// (a bearing that runs out of it ends the footprint kFailed, with the reason).
  ReachOptions reach;
  double tolerance = 1e-4;    ///< interpolation error allowed, relative to r, checked by direct solves
  /// Equally spaced on the half-plane from ahead to behind, both included (>= 3). With 3 (ahead,
  /// across, behind) they fix the spline's base ellipse, and the first checks are against it.
  int initial_bearings = 3;
  int max_bearings = 33;      ///< budget of solves on the half-plane, checks included
  /// An interval between solved bearings is split only while its halves are at least this wide
  /// (rad; pi / 64, 2.8 deg). Where a check still misses the tolerance that close, r itself is not
  /// smooth (a jump between nearby local optima of the bearing solves) and more bearings would only
  /// spend the budget there: the footprint ends kToleranceNotMet and names those bearings.
  double min_spacing = 0.04908738521234052;
  FootprintInterpolation interpolation = FootprintInterpolation::kHermite;
  /// The interpolation's base. Unset (the default): whichever of the ellipse, its ratio and the
  /// circle predicts the first checks better (the smaller largest error; in that order on a tie), chosen
  /// once from those checks, which cost no extra solve; the other levels and the contour use it.
  /// Set: that base throughout.
  std::optional<FootprintBase> base;
  /// The bearing solves stop sharpening control switches (MeshOptions::switch_settle) once two
  /// rounds in a row meet the mesh tolerance and move r by at most this fraction of `tolerance`
  /// (1e-5 of r at the default 1e-4), or by the reach options' own switch_settle where that is
  /// looser: the footprint needs r to a fraction of its tolerance, not to the reach's 1e-6. A slow
  /// lander's bearings otherwise creep for 14 rounds by 0.03-0.1 m a round (1 m/s: the footprint to
  /// 1e-4 in 10.2 s instead of 14.7 s; docs/moving-lander.md, "A slow lander, second session").
  /// A divert (solved with the reach options' own rule) may then land beyond its site by about
  /// that much more (the CLI test's recentred lander at a tolerance of 0.05: 2.3 m on 10.2 km).
  /// 0 (or the reach's switch_settle at 0, the rule off): the reach options' own.
  double bearing_switch_settle = 0.1;
  /// The bearing solves resolve control switches (MeshOptions::min_interval, normalised time)
  /// only down to this multiple of `tolerance` (2e-4 of the horizon, 0.05 s, at the default
  /// 1e-4; at most half the first mesh's interval, where no switch is split at all), or to the
  /// reach options' own min_interval where that is coarser. Switch clusters made up two thirds of
  /// a bearing's mesh at the reach's 5e-5, and the checks warm-started on those meshes paid for
  /// every interval. A switch resolved more coarsely is a less optimal control on
  /// as exact a trajectory (the mesh tolerance and the forward simulation are the same), so r comes
  /// out a little lower: measured by up to 0.16 of `tolerance` (one bearing 6.5e-7 higher, another
  /// of the nearby optima), and issue 14's footprint (30 m/s to 1e-4) in 1 448 Ipopt iterations
  /// instead of 1 632, 6.0-6.6 s instead of 7.9-9.7 s (docs/moving-lander.md, "Switches resolved to
  /// the footprint's tolerance"). 0: the reach options' own.
  double bearing_switch_resolution = 2.0;
  /// A check in an interval that halves an earlier check's interval, where that check missed by at
  /// most this (relative to r; 0: never), starts from a neighbour's refined solution and
  /// multipliers on its own mesh, moved in time (warp_time) so that its main engine's first burn
  /// and longest coast fall where the two neighbours' interpolate linearly to, instead of from
  /// the nearest neighbour's trajectory on the first uniform mesh (detail::warped_start: the
  /// interval end with multipliers and the smaller mesh; both ends must burn alike: warp_knots).
  /// The check keeps that neighbour's control
  /// smoothing. A warm-started solve keeps the switches of its start (docs/moving-lander.md,
  /// "What the bearings' spread is"), so the start must have them where the check's optimum
  /// does, which the interpolation gives only where r, and with it the trajectories, change
  /// little across the interval: the first checks (across 90 deg) have no earlier check and start
  /// as before. Measured (docs/moving-lander.md, "Checks from a warped neighbour"): issue 14's
  /// footprint in 1 632 Ipopt iterations instead of 2 893; at 80 m/s, where the earlier checks
  /// missed by 4e-3 to 5.2e-2, warped checks took up to 1 112 iterations instead of 323.
  double warp_below = 1e-3;
  /// ... and only when the two neighbours burn alike: each of their knots (first burn's start
  /// and end, longest coast's end) within this fraction of the longer horizon of the other's.
  /// A teardrop footprint's solve behind the lander coasts first where its neighbour at 135 deg
  /// burns; moved halfway between the two, the check took 857 Ipopt iterations on its first mesh.
  double warp_knots = 0.1;
  /// At or below this horizontal speed (m/s) the lander has no horizontal velocity: the footprint
  /// is the circle of the planar reach from its vertical velocity (kCircle).
  double rest_speed = 1e-9;
  /// Threads for the bearing solves (1: none are started; 0: one per hardware thread). The
  /// bearings are solved in batches whose solves depend only on earlier batches, so the
  /// footprint is identical for any number. With more than one, reach.solve.ipopt.cancel is
  /// called from the worker threads, concurrently, and reach.solve.on_iteration from them one
  /// call at a time.
  unsigned threads = 1;
  /// When the ground point lies outside the footprint (kGroundPointOutside about it) but the
  /// lander lands on its velocity's line, the footprint is solved again about the point of that
  /// line midway between its nearest and farthest landings (docs/moving-lander.md, "A footprint
  /// about another centre"): bearings, candidates and the contour are then about that point,
  /// Footprint::recentred says so and Footprint::center_km is where it is. false keeps the
  /// outcome.
  bool recentre = true;
};

enum class FootprintStatus {
  kSolved,              ///< every check met the tolerance
  /// No horizontal velocity (horizontal speed at most rest_speed): the planar reach from the
  /// lander's vertical velocity, the same along every bearing, so the footprint is its circle.
  /// At rest, or moving only up or down (the status was "at_rest" until 25 December 2026).
  kCircle,
  kToleranceNotMet,     ///< the bearing budget ran out, or a check at the minimum spacing missed the tolerance
  kGroundPointOutside,  ///< some bearing's farthest landing is behind the ground point (r <= 0)
  kCannotLand,          ///< no soft landing (fuel)
  kFailed,              ///< a bearing's solve failed (reason says which and why)
  kTimeLimit,           ///< the time limit (the reach options', for the whole footprint) ran out
  kCancelled,
};
const char* to_string(FootprintStatus s);
/// True when the footprint carries a contour.
inline bool has_contour(FootprintStatus s) {
  return s == FootprintStatus::kSolved || s == FootprintStatus::kCircle || s == FootprintStatus::kToleranceNotMet;
}

struct BearingSolve {
  double offset = 0.0;       ///< bearing minus the velocity's bearing, rad, in [0, pi]
  double r_m = 0.0;          ///< farthest landing along the bearing, m
  /// dr/dphi there, m/rad, from the solve's multipliers (bearing_derivative); 0 ahead and behind
  /// (the footprint's mirror symmetry); NaN when the solve gave none or has no solution.
  double slope_m_per_rad = 0.0;
  ReachStatus status = ReachStatus::kSolverFailure;
  /// Ipopt iterations of this solve; 0 when `reused`.
  int iterations = 0;
  /// Not solved again: a recentred footprint's bearing ahead or behind is the first sweep's
  /// planar solve on the velocity's axis (the same problem), lifted about the new centre.
  bool reused = false;
  /// A check started from a neighbour's refined solution moved in time
  /// (FootprintOptions::warp_below).
  bool warped = false;
  double seconds = 0.0;
  /// Relative error of the contour through the bearings solved before this one, at this
  /// bearing (a check); NaN for the initial bearings and for a solve without a solution.
  double check_error = 0.0;
  /// Ahead or behind (offset 0 or pi, to rounding): on the velocity's axis, its own mirror image.
  bool on_axis() const { return offset == 0.0 || std::abs(offset - units::kPi) < 1e-12; }
};

struct Footprint {
  FootprintStatus status = FootprintStatus::kFailed;
  std::string reason;
  std::optional<Contour> contour;  ///< km, about center_km
  /// Where the bearings, r and the contour are measured from, km on the map: the ground point,
  /// or, when `recentred`, the point on the velocity's line the footprint was solved about
  /// (FootprintOptions::recentre).
  Vec2 center_km{};
  /// The same centre from the lander's ground point, metres east and north: exactly the origin
  /// the bearings were solved about (zero unless `recentred`); center_km is it rounded onto the map.
  Vec2 center_offset_m{};
  bool recentred = false;
  double velocity_bearing = 0.0;   ///< rad, counter-clockwise from east
  double speed = 0.0;              ///< horizontal, m/s
  double vertical_velocity = 0.0;  ///< the lander's velocity up when it decides, m/s (< 0: descending)
  /// In solving order (a batch's in the batch's order). In a batch that ended the footprint,
  /// the solves after the one that ended it are listed too: they ran.
  std::vector<BearingSolve> solves;
  /// How `contour` interpolates: the options' choice, or kSpline when a solve gave no slope.
  FootprintInterpolation interpolation = FootprintInterpolation::kHermite;
  FootprintBase base = FootprintBase::kEllipse;  ///< the contour's base (FootprintOptions::base)
  /// The largest relative interpolation error of the last check in every final interval.
  double max_interpolation_error = 0.0;
  /// The largest error of the same checks in metres (each check's relative error times its r):
  /// the tolerance is a fraction of r at each check, so where r is small a large relative miss
  /// can be a small distance (docs/moving-lander.md, "A lander near its footprint's edge").
  double max_interpolation_error_m = 0.0;
  double ahead_km = 0.0, behind_km = 0.0, across_km = 0.0;  ///< r at the velocity, against it, at 90 deg
  /// Bearing solves run and their Ipopt iterations, every one: when `recentred`, both sweeps'
  /// (`solves` lists the last sweep's, whose `reused` ones are not solves), and in a batch that
  /// ended the footprint also those after the one that ended it.
  int bearing_solves = 0;
  int iterations = 0;
  double seconds = 0.0;
  std::optional<ReachResult> planar;  ///< kCircle: the planar reach
  /// The solved bearings' 3-D reach results by offset from the velocity's bearing (rad, in
  /// [0, pi]), about center_km: the divert's warm starts.
  std::map<double, ReachResult> results;
};

/// The lander's motion when it decides, as the summary, the map's caption and a circle's reason
/// state it: "at rest"; "no horizontal velocity, 50.0 m/s down" (or up); "30.0 m/s toward
/// 143.1 deg" (counter-clockwise from east), with ", 5.0 m/s down" when it also moves vertically.
/// A footprint from the planar solve (`planar` set: horizontal speed at most rest_speed) has no
/// horizontal velocity. Speeds under 0.1 m/s are given to two significant digits, so that none
/// reads as 0.0.
std::string describe_motion(const Footprint& footprint);

/// A velocity (m/s east, north, up) in the same words, for a figure's tooltip: "30.0 m/s toward
/// 143.1 deg, 5.0 m/s down", "no horizontal velocity, 50.0 m/s down", "at rest".
std::string describe_velocity(double east, double north, double up);

/// The divert to a chosen site: the 3-D reach along its bearing (docs/moving-lander.md), whose
/// landing point is the footprint's extent there, and its ground track on the map.
struct Divert {
  double bearing = 0.0;           ///< rad, counter-clockwise from east
  ReachResult reach;              ///< in the bearing's frame: x' along it, y' to its left
  Vec2 landing_km;                ///< where the trajectory lands, on the map
  double miss_km = 0.0;           ///< from the landing point to the site it was solved for
  std::vector<double> t;          ///< at every collocation node and midpoint, s
  std::vector<Vec2> ground_track_km;  ///< the surface point below the lander at each t, on the map
  /// The bearing frame's origin, km on the map (x' and y' of `reach` are measured from it): the
  /// lander's ground point, or a recentred footprint's centre (then `from_center`).
  Vec2 origin_km{};
  bool from_center = false;
  /// The footprint is a circle (kCircle) and the lander has no horizontal velocity: every bearing's 3-D
  /// problem is the planar one, so `reach` is the footprint's planar solve lifted onto the
  /// bearing (lift_planar_reach) and no solve of its own (its iterations and times are that solve's).
  bool from_footprint = false;
};

/// Solves the divert along `bearing` (about the footprint's center_km) to `site_km` (a candidate
/// on the footprint), warm-started
/// from the footprint's nearest solved bearing on the same side of the velocity. A circle (kCircle)
/// for a lander with no horizontal velocity (a vertical one only) is not solved again: its
/// planar solve is lifted onto the bearing (Divert::from_footprint; the same trajectory, to the
/// bit, that solving it would give with ReachOptions::planar_on_axis). Throws InvalidParameter
/// as solve_bearing_reach does, and ("footprint.center_offset_m") when the footprint's centre in
/// metres does not match its center_km about `ground_point_km` (within 1 mm), or is not zero for a
/// footprint that is not recentred.
Divert solve_divert(const VehicleParams& vehicle, Vec2 ground_point_km, const Eigen::Vector3d& velocity,
                    const Footprint& footprint, double bearing, Vec2 site_km, const ReachOptions& options);

/// Throws InvalidParameter for invalid parameters, options or a non-finite velocity.
Footprint solve_footprint(const VehicleParams& vehicle, Vec2 ground_point_km, const Eigen::Vector3d& velocity,
                          const FootprintOptions& options = {});

}  // namespace lunarsite
