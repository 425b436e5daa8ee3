#include "lunarsite/footprint.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "lunarsite/bearing_reach.hpp"
#include "lunarsite/collocation/time_warp.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/units.hpp"
#include "footprint_common.hpp"
#include "reach_common.hpp"

namespace lunarsite {

const char* to_string(FootprintStatus s) {
  switch (s) {
    case FootprintStatus::kSolved: return "solved";
    case FootprintStatus::kCircle: return "circle";
    case FootprintStatus::kToleranceNotMet: return "tolerance_not_met";
    case FootprintStatus::kGroundPointOutside: return "ground_point_outside";
    case FootprintStatus::kCannotLand: return "cannot_land";
    case FootprintStatus::kFailed: return "failed";
    case FootprintStatus::kTimeLimit: return "time_limit";
    case FootprintStatus::kCancelled: return "cancelled";
  }
  return "unknown";
}

const char* to_string(FootprintInterpolation i) {
  return i == FootprintInterpolation::kHermite ? "hermite" : "spline";
}

const char* to_string(FootprintBase b) {
  switch (b) {
    case FootprintBase::kEllipse: return "ellipse";
    case FootprintBase::kEllipseRatio: return "ellipse_ratio";
    case FootprintBase::kCircle: return "circle";
  }
  return "unknown";
}

namespace {
using Clock = std::chrono::steady_clock;
using detail::g3;

// A bearing in a reason, in degrees in [0, 360) with two decimals (or `decimals`), as the planner
// prints them (std::to_string printed "90.000000", and offsets from the velocity could pass 360).
std::string bearing_deg(double rad, int decimals = 2) {
  const double d = units::bearing_deg(rad);
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", decimals, d >= 360.0 - 0.5 * std::pow(10.0, -decimals) ? 0.0 : d);
  return b;
}

// A speed in m/s: one decimal, or two significant digits under 0.1 (never "0.0" for a motion).
std::string speed_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, std::abs(v) >= 0.1 ? "%.1f" : "%.2g", std::abs(v));
  return b;
}

// The footprint's end when a bearing's solve (or, at rest, the planar one) has no solution and
// the footprint does not go on without it.
FootprintStatus footprint_status(ReachStatus s) {
  switch (s) {
    case ReachStatus::kCancelled: return FootprintStatus::kCancelled;
    case ReachStatus::kCannotLand: return FootprintStatus::kCannotLand;
    case ReachStatus::kTimeLimit: return FootprintStatus::kTimeLimit;
    default: return FootprintStatus::kFailed;
  }
}

// The base of the footprint's spline: the ellipse through the solves ahead (offset 0) and behind
// (pi) with its axis on the velocity, and across (pi / 2) when that bearing is solved (else a
// circle about the ellipse's centre). A lander's footprint is close to its reach at rest carried
// along by its velocity; the spline then interpolates only the difference, which is small and
// smooth: on the bundled moving lander 13 bearing solves reach 1e-4 instead of 27
// (docs/moving-lander.md).
Ellipse footprint_base(double psi, const std::map<double, double>& r_by_offset) {
  // The first solves are at offsets pi i / (n - 1): 0 and pi (to rounding) first and last.
  const double ahead = r_by_offset.begin()->second / 1000, behind = r_by_offset.rbegin()->second / 1000;
  Ellipse e;
  e.axis = psi, e.offset = (ahead - behind) / 2, e.along = (ahead + behind) / 2;
  e.across = e.along;
  for (const auto& [d, r] : r_by_offset)
    if (std::abs(d - units::kPi / 2) < 1e-12) e.across = r / 1000 / std::sqrt(1 - (e.offset / e.along) * (e.offset / e.along));
  return e;
}

// The contour through the half-plane's solves (r and slope dr/dphi, m and m/rad, by offset),
// mirrored about the velocity's bearing psi (r(psi - d) = r(psi + d), so the slope changes
// sign), about the base ellipse (added back, or for kEllipseRatio with Hermite a factor) or, for
// kCircle, a circle (a constant: r itself is interpolated): Hermite when asked and every slope is
// known, else the spline; `used` says which.
Contour mirrored_contour(Vec2 center, double psi, const std::map<double, double>& r_by_offset,
                         const std::map<double, double>& slope_by_offset, FootprintInterpolation how,
                         FootprintInterpolation* used, FootprintBase base_kind) {
  struct Point {
    double bearing, r, slope;
  };
  std::vector<Point> pts;
  auto wrap = [](double a) { return a - units::kTwoPi * std::floor(a / units::kTwoPi); };
  bool slopes = how == FootprintInterpolation::kHermite;
  for (const auto& [d, r] : r_by_offset) {
    const double s = slope_by_offset.at(d) / 1000;
    slopes = slopes && std::isfinite(s);
    pts.push_back({wrap(psi + d), r / 1000, s});
    if (d > 0 && d < units::kPi) pts.push_back({wrap(psi - d), r / 1000, -s});
  }
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.bearing < b.bearing; });
  std::vector<double> b, v, s;
  for (const Point& p : pts) b.push_back(p.bearing), v.push_back(p.r), s.push_back(p.slope);
  Ellipse base = footprint_base(psi, r_by_offset);
  if (base_kind == FootprintBase::kCircle)  // a constant base: the interpolation is of r itself
    base.offset = 0, base.along = base.across = r_by_offset.begin()->second / 1000;
  if (used) *used = slopes ? FootprintInterpolation::kHermite : FootprintInterpolation::kSpline;
  if (slopes && base_kind == FootprintBase::kEllipseRatio) return Contour::hermite_ratio(center, b, v, s, base);
  return slopes ? Contour::hermite(center, b, v, s, base) : Contour::spline(center, b, v, base);
}
}  // namespace

namespace {
std::string motion_text(double speed, double bearing, double vz) {
  const std::string vertical = speed_text(vz) + (vz < 0 ? " m/s down" : " m/s up");
  if (speed == 0.0) return vz == 0.0 ? "at rest" : "no horizontal velocity, " + vertical;
  return speed_text(speed) + " m/s toward " + bearing_deg(bearing, 1) + " deg" +
         (vz == 0.0 ? std::string() : ", " + vertical);
}
}  // namespace

std::string describe_motion(const Footprint& f) {
  // horizontal speed at most rest_speed (planar): no sweep, no horizontal velocity
  return motion_text(f.planar ? 0.0 : f.speed, f.velocity_bearing, f.vertical_velocity);
}

std::string describe_velocity(double east, double north, double up) {
  const double speed = std::hypot(east, north);
  return motion_text(speed, speed > 0 ? std::atan2(north, east) : 0.0, up);
}

std::optional<Contour> detail::footprint_contour(Vec2 center, double psi, const std::map<double, double>& r_by_offset,
                                                 const std::map<double, double>& slope_by_offset,
                                                 FootprintInterpolation how, FootprintInterpolation* used,
                                                 FootprintBase base) {
  try {
    return mirrored_contour(center, psi, r_by_offset, slope_by_offset, how, used, base);
  } catch (const InvalidParameter& e) {
    if (e.field() != "contour.radii") throw;
    return std::nullopt;
  }
}

Footprint solve_footprint(const VehicleParams& p, Vec2 center, const Eigen::Vector3d& velocity,
                          const FootprintOptions& o) {
  p.validate();
  if (!velocity.allFinite()) throw InvalidParameter("velocity", "must be finite");
  if (!std::isfinite(center.x) || !std::isfinite(center.y)) throw InvalidParameter("ground_point", "must be finite");
  if (!(o.tolerance > 0)) throw InvalidParameter("footprint.tolerance", "must be > 0");
  if (!(o.warp_below >= 0)) throw InvalidParameter("footprint.warp_below", "must be >= 0 (0: never)");
  if (!(o.warp_knots >= 0) || !std::isfinite(o.warp_knots))
    throw InvalidParameter("footprint.warp_knots", "must be finite and >= 0");
  if (o.initial_bearings < 3) throw InvalidParameter("footprint.initial_bearings", "must be >= 3");
  if (o.max_bearings < o.initial_bearings) throw InvalidParameter("footprint.max_bearings", "must be >= initial_bearings");
  if (!(o.rest_speed >= 0)) throw InvalidParameter("footprint.rest_speed", "must be >= 0");
  if (!(o.min_spacing > 0 && o.min_spacing < units::kPi)) throw InvalidParameter("footprint.min_spacing", "must be in (0, pi)");
  if (!(o.bearing_switch_settle >= 0) || !std::isfinite(o.bearing_switch_settle))
    throw InvalidParameter("footprint.bearing_switch_settle", "must be finite and >= 0");
  if (!(o.bearing_switch_resolution >= 0) || !std::isfinite(o.bearing_switch_resolution))
    throw InvalidParameter("footprint.bearing_switch_resolution", "must be finite and >= 0");
  validate(o.reach.solve);
  const auto t0 = Clock::now();
  std::map<double, ReachResult> results;  // the solved bearings, for warm starts
  auto done = [&](Footprint& f) {
    f.results = std::move(results);
    f.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return f;
  };
  Footprint f;
  f.speed = velocity.head<2>().norm();
  f.velocity_bearing = f.speed > 0 ? std::atan2(velocity[1], velocity[0]) : 0.0;
  f.vertical_velocity = velocity[2];
  f.center_km = center;

  if (f.speed <= o.rest_speed) {  // the paper's circle
    PlanarStart start;
    start.vh = velocity[2];
    ReachResult r = solve_reach(p, start, o.reach);
    f.iterations = r.iterations;
    if (!has_solution(r.status)) {
      f.status = footprint_status(r.status);
    } else {
      f.status = FootprintStatus::kCircle;
      f.contour = Contour::circle(center, r.x_max / 1000);
      f.ahead_km = f.behind_km = f.across_km = r.x_max / 1000;
    }
    // Says why there is no sweep: a lander falling at 50 m/s is not at rest, but its footprint
    // is still the circle (the status and speed alone read as a lander at rest).
    f.planar = std::move(r);
    f.reason = describe_motion(f) + (f.contour ? ": the footprint is the planar reach's circle; " : ": the planar reach: ") +
               f.planar->reason;
    return done(f);
  }

  const double psi = f.velocity_bearing;
  // The sweep about `ctr` (km on the map; `origin` the same point in m from the ground point,
  // where each bearing's ray starts): it fills f (status, reason, solves, contour, extremes) and
  // `results`, and leaves in axis_ahead / axis_behind the farthest landings ahead and behind on
  // the velocity's line from the first batch (m from ctr; NaN where that solve has none).
  double axis_ahead = NAN, axis_behind = NAN;
  // The planar solves on the velocity's axis (ReachOptions::planar_on_axis) by their start: a
  // sweep about another centre on that axis poses the same planar problems, moved along it, so
  // it lifts these instead of solving them again (BearingSolve::reused). Filled between batches.
  std::map<std::pair<double, double>, ReachResult> planar_on_axis;
  auto sweep = [&](Vec2 ctr, const Eigen::Vector2d& origin, const std::string& about) {
    std::map<double, double> r_by_offset;    // solved r, m
    std::map<double, double> slope_by_offset;  // their dr/dphi, m/rad (NaN: not known)
    // The bearings are solved in batches: the initial ones, then the middles of every interval
    // still open. A batch's solves depend only on what earlier batches solved (each starts from
    // the trajectory of the nearest bearing solved before the batch, on the first mesh; its mesh
    // and multipliers carried over cost more, docs/moving-lander.md; the initial bearings from
    // the built-in guess), so they run on `threads` threads at once, and their results are taken
    // in the batch's order: the footprint is the same for any number of threads.
    // The interpolation's base: FootprintOptions::base, or chosen by the first checks.
    FootprintBase base = o.base.value_or(FootprintBase::kEllipse);
    bool base_chosen = o.base.has_value();
    struct Job {
      double offset, predicted;  // predicted r (m) by the contour before the batch; NaN: an initial bearing
      const ReachResult* from;
      ReachResult result;
      std::optional<ReachResult> planar = {};  // a planar solve on the axis, for planar_on_axis
      std::pair<double, double> start = {};     // its start (vx, vh)
      bool reused = false;                      // lifted from planar_on_axis, no solve
      std::optional<ReachResult> warped = {};   // a neighbour moved in time (warp_below): its start
      double predicted_by_base[3] = {NAN, NAN, NAN};  // the first checks: predicted about each base
    };
    const unsigned threads = o.threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : o.threads;
    // The caller's per-round callback is never entered by two solves at once (it may be from
    // either worker thread).
    std::mutex on_iteration_mutex;
    std::function<void(const MeshIteration&)> on_iteration;
    if (o.reach.solve.on_iteration)
      on_iteration = [&on_iteration_mutex, user = o.reach.solve.on_iteration](const MeshIteration& h) {
        const std::lock_guard<std::mutex> lock(on_iteration_mutex);
        user(h);
      };
    auto solve_batch = [&](std::vector<Job>& jobs) {
      std::atomic<std::size_t> next{0};  // the next job to start (past the end once all have)
      std::atomic<unsigned> running{0};  // solves under way
      auto solve_one = [&](Job& jb) {
        // The reach options' time limit is the whole footprint's: each solve gets what is left.
        ReachOptions ro = detail::bearing_options(o);
        ro.solve.on_iteration = on_iteration;
        const double left = o.reach.solve.time_limit - std::chrono::duration<double>(Clock::now() - t0).count();
        ro.solve.time_limit = std::max(1e-3, left);  // solve_ocp caps each Ipopt run at what is left of it
        // The KKT solver's second thread only where the batch leaves a core for it: from the
        // start when it has a core per solve and chain, else once no job is left to start and
        // this solve has a core to spare (the others done). The results are the same bits
        // either way, so the footprint does not depend on the timing.
        if (threads < 2 * jobs.size()) {
          if (o.reach.solve.ipopt.kkt_threads >= 2 && !o.reach.solve.ipopt.kkt_threads_now)
            ro.solve.ipopt.kkt_threads_now = [&] {
              return next.load() >= jobs.size() && 2 * running.load() <= threads ? 2 : 1;
            };
          ro.solve.ipopt.kkt_threads = 1;
        }
        running.fetch_add(1);
        struct Done {
          std::atomic<unsigned>& n;
          ~Done() { n.fetch_sub(1); }
        } done{running};
        // On the axis the bearing's problem is the planar one (solve_bearing_reach would solve and
        // lift it the same way): solved once per start, then lifted about each centre.
        const std::optional<PlanarStart> axis =
            o.reach.planar_on_axis ? planar_start_on_axis(p, psi + jb.offset, velocity, origin) : std::nullopt;
        if (!axis) {
          if (jb.warped) {
            jb.result = solve_bearing_reach(p, psi + jb.offset, velocity, detail::warped_check_options(ro, *jb.warped),
                                            &*jb.warped, true, origin);
          } else {
            jb.result = solve_bearing_reach(p, psi + jb.offset, velocity, ro, jb.from, false, origin);
          }
          return;
        }
        const auto t_start = Clock::now();
        const auto known = planar_on_axis.find({axis->vx, axis->vh});
        const ReachResult* planar = known != planar_on_axis.end() ? &known->second : nullptr;
        if (!planar) {
          ReachOptions po = ro;
          po.simulate = false;
          jb.planar = solve_reach(p, *axis, po);
          jb.start = {axis->vx, axis->vh};
          planar = &*jb.planar;
        }
        jb.reused = known != planar_on_axis.end();
        if (planar->trajectory.empty()) {
          jb.result = *planar;
          jb.result.duals = {};
        } else {
          jb.result = lift_planar_reach(p, psi + jb.offset, velocity, *planar, ro, origin);
        }
        jb.result.total_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
      };
      const std::size_t workers = std::min<std::size_t>(threads, jobs.size());
      if (workers <= 1) {
        for (Job& jb : jobs) solve_one(jb);
        return;
      }
      // Largest offset first: the solves behind the lander (it first brakes against its velocity)
      // take 2-4 times the others, and a batch waits for its slowest. (The order in which a batch
      // is solved changes no result.)
      std::vector<std::exception_ptr> errors(workers);
      std::vector<std::size_t> order(jobs.size());
      for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return jobs[a].offset > jobs[b].offset; });
      auto work = [&](std::size_t w) {
        try {
          for (std::size_t k; (k = next.fetch_add(1)) < jobs.size();) solve_one(jobs[order[k]]);
        } catch (...) {
          errors[w] = std::current_exception();
          next = jobs.size();
        }
      };
      std::vector<std::thread> pool;
      for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w);
      work(0);
      for (std::thread& t : pool) t.join();
      for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
    };
    auto nearest = [&](double d) {
      const ReachResult* from = nullptr;
      double best = std::numeric_limits<double>::infinity();
      for (const auto& [od, res] : results)
        if (std::abs(od - d) < best && has_solution(res.status)) best = std::abs(od - d), from = &res;
      return from;
    };
    // Every solve of a batch counts, also those after one that ends the footprint.
    auto count = [&](const std::vector<Job>& jobs) {
      for (const Job& jb : jobs)
        if (!jb.reused) f.iterations += jb.result.iterations, ++f.bearing_solves;
    };
    // Lists a solved job among the footprint's solves (a solve without a solution has no r, slope
    // or check error: NaN).
    auto record = [&](const Job& jb) -> BearingSolve {
      const double d = jb.offset;
      const ReachResult& r = jb.result;
      BearingSolve s;
      s.offset = d, s.r_m = r.x_max, s.status = r.status, s.seconds = r.total_seconds;
      s.reused = jb.reused, s.iterations = jb.reused ? 0 : r.iterations;
      s.warped = jb.warped.has_value();
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const bool solved = has_solution(r.status);
      s.check_error = std::isnan(jb.predicted) || !solved ? nan : std::abs(jb.predicted - r.x_max) / r.x_max;
      // Ahead and behind the slope is zero by the mirror symmetry (the solves give it to rounding).
      s.slope_m_per_rad = !solved ? nan : s.on_axis() ? 0.0 : bearing_derivative(r, psi + d, velocity, origin);
      f.solves.push_back(s);
      return f.solves.back();
    };
    // Takes a solved job into the footprint; false (with the status set) when the footprint ends.
    // `landed` is a solve of the same batch with a solution, if any (taken or not).
    auto take = [&](Job& jb, const Job* landed) {
      const double d = jb.offset;
      ReachResult& r = jb.result;
      const double slope = record(jb).slope_m_per_rad;
      if (!has_solution(r.status)) {
        const std::string at = "bearing " + bearing_deg(psi + d) + " deg";
        if (r.status == ReachStatus::kCannotLand && (!results.empty() || landed)) {
          // Another bearing lands (before this batch or in it, whatever the batch's order): no
          // landing on this ray means the region misses the ray.
          f.status = FootprintStatus::kGroundPointOutside;
          const double other = results.empty() ? landed->offset : results.begin()->first;
          const double out = results.empty() ? landed->result.x_max : results.begin()->second.x_max;
          char lands[48];
          std::snprintf(lands, sizeof lands, " deg lands (%.3f km out)", out / 1000);
          f.reason = "no soft landing on the ray at " + at + " (" + r.reason + "), while bearing " +
                     bearing_deg(psi + other) + lands +
                     ": " + about + " lies outside the footprint, or the footprint is not star-shaped about it";
        } else {
          f.status = footprint_status(r.status);
          f.reason = at + ": " + r.reason;
        }
        return false;
      }
      if (r.x_max <= 0) {
        f.status = FootprintStatus::kGroundPointOutside;
        char behind[32];
        std::snprintf(behind, sizeof behind, "%.1f", -r.x_max);
        f.reason = "the farthest soft landing along bearing " + bearing_deg(psi + d) + " deg is " + behind +
                   " m behind " + about + ": it lies outside the footprint";
        return false;
      }
      r_by_offset[d] = r.x_max;
      slope_by_offset[d] = slope;
      results[d] = std::move(r);
      return true;
    };
    // Takes a batch in its order; when one of its solves ends the footprint, the solves after it
    // are still listed (they ran), and false is returned.
    auto take_all = [&](std::vector<Job>& jobs) {
      const Job* landed = nullptr;
      for (const Job& jb : jobs)
        if (!landed && has_solution(jb.result.status)) landed = &jb;
      for (std::size_t k = 0; k < jobs.size(); ++k)
        if (!take(jobs[k], landed)) {
          for (std::size_t j = k + 1; j < jobs.size(); ++j) record(jobs[j]);
          return false;
        }
      return true;
    };

    const int n0 = o.initial_bearings;
    {
      std::vector<Job> first;
      for (int i = 0; i < n0; ++i)
        first.push_back({units::kPi * i / (n0 - 1), std::numeric_limits<double>::quiet_NaN(), nullptr, {}});
      solve_batch(first);
      count(first);
      for (Job& jb : first)  // the axis' planar solves (ahead, behind), whatever the batch's outcome
        if (jb.planar && !jb.planar->trajectory.empty()) planar_on_axis.emplace(jb.start, std::move(*jb.planar));
      if (has_solution(first.front().result.status)) axis_ahead = first.front().result.x_max;
      if (has_solution(first.back().result.status)) axis_behind = first.back().result.x_max;
      if (!take_all(first)) return;
    }

    // Check every interval at its middle; split it while the check misses the tolerance.
    std::vector<std::pair<double, double>> open;
    std::map<std::pair<double, double>, double> parent_error;  // an open interval's by its ends: the check it halves
    for (int i = 0; i + 1 < n0; ++i) open.emplace_back(units::kPi * i / (n0 - 1), units::kPi * (i + 1) / (n0 - 1));
    bool budget = false;
    std::vector<double> unresolved;  // offsets of checks that missed at the minimum spacing
    while (!open.empty()) {
      const int room = o.max_bearings - static_cast<int>(f.solves.size());
      if (room <= 0) {
        budget = true;
        break;
      }
      const std::size_t take_n = std::min(open.size(), static_cast<std::size_t>(room));
      std::vector<Job> batch;
      // A curve through the bearings so far that reaches r <= 0 somewhere predicts nothing: each
      // check is then against r = 0 (error 1), and every open interval is split. A footprint far
      // thinner across its centre than along it does that at first (a lander at 150 m/s: 0.39 km
      // ahead and behind the middle of its landings, 2.6 km across).
      // The first checks are predicted about every base (kBases' order breaks ties; the first is
      // the default's), the others about the chosen one.
      constexpr FootprintBase kBases[] = {FootprintBase::kEllipse, FootprintBase::kEllipseRatio, FootprintBase::kCircle};
      std::optional<Contour> alternatives[3];
      for (int b = 0; b < (base_chosen ? 0 : 3); ++b)
        alternatives[b] =
            detail::footprint_contour(ctr, psi, r_by_offset, slope_by_offset, o.interpolation, nullptr, kBases[b]);
      const std::optional<Contour> predicted =
          base_chosen ? detail::footprint_contour(ctr, psi, r_by_offset, slope_by_offset, o.interpolation, nullptr, base)
                      : alternatives[0];
      for (std::size_t k = 0; k < take_n; ++k) {
        const double m = 0.5 * (open[k].first + open[k].second);
        batch.push_back({m, predicted ? predicted->radius_at(psi + m) * 1000 : 0.0, nearest(m), {}});
        const auto parent = parent_error.find(open[k]);
        if (parent != parent_error.end() && parent->second <= o.warp_below) {
          const auto a = results.find(open[k].first), b = results.find(open[k].second);
          if (a != results.end() && b != results.end()) {
            const double share = (m - a->first) / (b->first - a->first);
            batch.back().warped = detail::warped_start(p, a->second, b->second, share, o.warp_knots);
          }
        }
        if (!base_chosen)
          for (int b = 0; b < 3; ++b)
            batch.back().predicted_by_base[b] = alternatives[b] ? alternatives[b]->radius_at(psi + m) * 1000 : 0.0;
      }
      solve_batch(batch);
      count(batch);
      if (!base_chosen) {  // the base that predicted these first checks best, from here on
        double worst[3] = {0, 0, 0};
        for (const Job& jb : batch)
          if (has_solution(jb.result.status) && jb.result.x_max > 0)
            for (int b = 0; b < 3; ++b)
              worst[b] = std::max(worst[b], std::abs(jb.predicted_by_base[b] - jb.result.x_max) / jb.result.x_max);
        int best = 0;
        for (int b = 1; b < 3; ++b)
          if (worst[b] < worst[best]) best = b;
        base = kBases[best];
        for (Job& jb : batch) jb.predicted = jb.predicted_by_base[best];
        base_chosen = true;
      }
      if (!take_all(batch)) return;
      std::vector<std::pair<double, double>> next(open.begin() + static_cast<std::ptrdiff_t>(take_n), open.end());
      const std::size_t listed = f.solves.size() - take_n;  // the batch's first entry in f.solves
      for (std::size_t k = 0; k < take_n; ++k) {
        const auto [a, b] = open[k];
        const double m = batch[k].offset, err = f.solves[listed + k].check_error;
        if (err > o.tolerance && 0.5 * (b - a) >= o.min_spacing) {
          next.emplace_back(a, m), next.emplace_back(m, b);
          parent_error[{a, m}] = parent_error[{m, b}] = err;
        } else {
          if (err > o.tolerance) unresolved.push_back(m);
          f.max_interpolation_error = std::max(f.max_interpolation_error, err);
          f.max_interpolation_error_m = std::max(f.max_interpolation_error_m, err * f.solves[listed + k].r_m);
        }
      }
      open.swap(next);
    }
    f.contour =
        detail::footprint_contour(ctr, psi, r_by_offset, slope_by_offset, o.interpolation, &f.interpolation, base);
    f.base = base;
    if (!f.contour) {
      f.status = FootprintStatus::kFailed;
      f.reason = "the curve through the " + std::to_string(r_by_offset.size()) +
                 " solved bearings (mirrored) reaches r <= 0 between them" +
                 (budget ? " when the bearing budget (" + std::to_string(o.max_bearings) + " solves) is spent" : "") +
                 ": no contour about " + about + " (a footprint too thin there for its interpolation)";
      return;
    }
    f.ahead_km = r_by_offset.begin()->second / 1000;
    f.behind_km = r_by_offset.rbegin()->second / 1000;
    f.across_km = f.contour->radius_at(psi + units::kPi / 2);
    if (budget) {
      f.status = FootprintStatus::kToleranceNotMet;
      f.reason = "bearing budget (" + std::to_string(o.max_bearings) + " solves) spent with " +
                 std::to_string(open.size()) + " intervals unchecked or above the tolerance";
    } else if (!unresolved.empty()) {
      f.status = FootprintStatus::kToleranceNotMet;
      std::string at;
      for (double d : unresolved) at += (at.empty() ? "" : ", ") + bearing_deg(psi + d);
      f.reason = "the check at bearing(s) " + at + " deg misses the tolerance " + g3(o.tolerance) +
                 " (interpolation error up to " + g3(f.max_interpolation_error) + ", " +
                 g3(f.max_interpolation_error_m) + " m) where a further split would put " +
                 "solved bearings closer than min_spacing (" + g3(o.min_spacing / units::kDeg) +
                 " deg): r is not smooth there (nearby local optima of the bearing solves)";
    } else {
      f.status = FootprintStatus::kSolved;
      f.reason = "interpolation error at most " + g3(f.max_interpolation_error) + " of r, " +
                 g3(f.max_interpolation_error_m) + " m (tolerance " +
                 g3(o.tolerance) + ")";
    }
  };
  sweep(center, Eigen::Vector2d::Zero(), "the ground point");
  // A ground point outside the footprint, with landings on the velocity's line: again about the
  // middle of that line's landings (inside the region when it is convex along the line).
  if (f.status == FootprintStatus::kGroundPointOutside && o.recentre && std::isfinite(axis_ahead) &&
      std::isfinite(axis_behind) && axis_ahead + axis_behind > 0) {
    const double shift = (axis_ahead - axis_behind) / 2;  // m along the velocity
    const Eigen::Vector2d origin(shift * std::cos(psi), shift * std::sin(psi));
    const Vec2 ctr{center.x + origin[0] / 1000, center.y + origin[1] / 1000};
    const std::string outside = f.reason;
    const int first_solves = f.bearing_solves;
    const int first_iterations = f.iterations;
    f = Footprint{};
    f.speed = velocity.head<2>().norm(), f.velocity_bearing = psi;
    f.iterations = first_iterations, f.bearing_solves = first_solves;
    results.clear();
    char where[200];
    if (axis_behind < 0)
      std::snprintf(where, sizeof where,
                    "the point %.3f km ahead of the ground point on the velocity's line, midway between the landings "
                    "there nearest to it and farthest from it (%.3f and %.3f km ahead)",
                    shift / 1000, -axis_behind / 1000, axis_ahead / 1000);
    else
      std::snprintf(where, sizeof where,
                    "the point %.3f km %s the ground point on the velocity's line, midway between its landings there "
                    "(%.3f km behind and %.3f km ahead)",
                    std::abs(shift) / 1000, shift >= 0 ? "ahead of" : "behind", axis_behind / 1000, axis_ahead / 1000);
    sweep(ctr, origin, "that point");
    f.recentred = true;
    f.center_km = ctr;
    f.center_offset_m = {origin[0], origin[1]};
    f.reason = "the ground point lies outside the footprint (" + outside + ", after " + std::to_string(first_solves) +
               " bearing solves); about " + where + ": " + f.reason;
    return done(f);
  }
  return done(f);
}

}  // namespace lunarsite

namespace lunarsite {

Divert solve_divert(const VehicleParams& p, Vec2 ground_point_km, const Eigen::Vector3d& velocity,
                    const Footprint& f, double bearing, Vec2 site_km, const ReachOptions& options) {
  // The sweep's origin in metres and the centre on the map must name the same point (the ground
  // track is drawn from center_km, the solve is about center_offset_m).
  const Eigen::Vector2d from_map = f.recentred ? Eigen::Vector2d((f.center_km.x - ground_point_km.x) * 1000,
                                                                 (f.center_km.y - ground_point_km.y) * 1000)
                                               : Eigen::Vector2d::Zero();
  if (!((from_map - Eigen::Vector2d(f.center_offset_m.x, f.center_offset_m.y)).norm() <= 1e-3))
    throw InvalidParameter("footprint.center_offset_m",
                           f.recentred ? "does not match center_km about the ground point (within 1 mm)"
                                       : "must be zero for a footprint about the ground point (not recentred)");
  Divert d;
  d.bearing = bearing;
  // The nearest solved bearing on the same side of the velocity (offsets are in [0, pi]; the
  // mirrored half has no solves of its own): its trajectory is the warm start.
  const double off = std::remainder(bearing - f.velocity_bearing, units::kTwoPi);
  const ReachResult* from = nullptr;
  if (off >= 0) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [od, res] : f.results)
      if (std::abs(od - off) < best && has_solution(res.status)) best = std::abs(od - off), from = &res;
  }
  const bool reuse = f.status == FootprintStatus::kCircle && options.planar_on_axis && f.planar &&
                     !f.planar->trajectory.empty() && velocity[0] == 0.0 && velocity[1] == 0.0;
  if (reuse) {  // a vertical velocity only: every bearing is the footprint's planar problem
    d.reach = lift_planar_reach(p, bearing, velocity, *f.planar, options);
    d.from_footprint = true;
  } else {
    // About the footprint's centre (the ground point unless recentred): the ray from there.
    const Eigen::Vector2d origin(f.center_offset_m.x, f.center_offset_m.y);  // zero unless recentred
    d.reach = solve_bearing_reach(p, bearing, velocity, options, from, false, origin);
  }
  const Vec2 u = unit(bearing), n{-u.y, u.x};  // along the bearing, and to its left
  const Vec2 o = f.recentred ? f.center_km : ground_point_km;  // the bearing frame's origin
  d.origin_km = o, d.from_center = f.recentred;
  auto on_map = [&](const Eigen::VectorXd& x) { return o + (x[0] / 1000) * u + (x[1] / 1000) * n; };
  if (!d.reach.trajectory.empty()) {
    const auto& tn = d.reach.trajectory.node_times();
    for (std::size_t k = 0; k < tn.size(); ++k)
      for (int half = 0; half < 2 && !(half == 1 && k + 1 == tn.size()); ++half) {
        const double t = half == 0 ? tn[k] : 0.5 * (tn[k] + tn[k + 1]);
        d.t.push_back(t);
        d.ground_track_km.push_back(on_map(d.reach.trajectory.state(t)));
      }
    d.landing_km = d.ground_track_km.back();
    d.miss_km = distance(d.landing_km, site_km);
  }
  return d;
}

namespace detail {

std::optional<ReachResult> warped_start(const VehicleParams& p, const ReachResult& a, const ReachResult& b, double share,
                                        double knots) {
  const ReachResult* src = nullptr;
  for (const ReachResult* r : {&a, &b})
    if (!r->trajectory.empty() && !r->duals.empty() &&
        (!src || r->trajectory.intervals() < src->trajectory.intervals()))
      src = r;
  if (!src || a.trajectory.empty() || b.trajectory.empty()) return std::nullopt;
  const std::optional<BurnShape> sa = burn_shape(a.trajectory, 0, p.td_min, p.td_max);
  const std::optional<BurnShape> sb = burn_shape(b.trajectory, 0, p.td_min, p.td_max);
  const std::optional<BurnShape> ss = src == &a ? sa : sb;
  if (!sa || !sb) return std::nullopt;
  const double ta = a.trajectory.final_time(), tb = b.trajectory.final_time();
  // The same structure on both sides: every knot within `knots` of the horizon of the other's.
  const double horizon = std::max(ta, tb);
  for (const auto& [x, y] : {std::pair{sa->on, sb->on}, {sa->off, sb->off}, {sa->coast_end, sb->coast_end}})
    if (std::abs(x * ta - y * tb) > knots * horizon) return std::nullopt;
  const double tf = (1 - share) * ta + share * tb;
  auto lerp = [&](double x, double y) { return ((1 - share) * x * ta + share * y * tb) / tf; };
  std::vector<double> from{0.0, ss->on, ss->off}, to{0.0, lerp(sa->on, sb->on), lerp(sa->off, sb->off)};
  if (ss->coast_end < 1.0) from.push_back(ss->coast_end), to.push_back(lerp(sa->coast_end, sb->coast_end));
  from.push_back(1.0), to.push_back(1.0);
  for (std::size_t i = 1; i < from.size(); ++i)
    if (!(from[i] > from[i - 1]) || !(to[i] > to[i - 1])) return std::nullopt;
  const Lander3dModel model(p);
  WarpedStart w = warp_time(model, src->trajectory, src->duals, from, to, tf);
  ReachResult out;
  out.trajectory = std::move(w.trajectory);
  out.duals = std::move(w.duals);
  out.history = src->history;
  return out;
}

ReachOptions bearing_options(const FootprintOptions& o) {
  ReachOptions ro = o.reach;
  if (ro.solve.mesh.switch_settle > 0)
    ro.solve.mesh.switch_settle = std::max(ro.solve.mesh.switch_settle, o.bearing_switch_settle * o.tolerance);
  // No coarser than half the first mesh's interval: the jump pass then splits none of them.
  ro.solve.mesh.min_interval = std::max(
      ro.solve.mesh.min_interval,
      std::min(o.bearing_switch_resolution * o.tolerance, 0.5 / ro.solve.mesh.initial_intervals));
  return ro;
}

ReachOptions warped_check_options(ReachOptions o, const ReachResult& start) {
  const bool smoothed = !start.history.empty() && start.history.back().control_smoothing > 0;
  o.solve.mesh.smoothing_trigger = smoothed ? 0 : std::numeric_limits<int>::max();
  return o;
}
}  // namespace detail

}  // namespace lunarsite
