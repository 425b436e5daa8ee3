#pragma once
/// @file collocation/time_warp.hpp
/// A solved trajectory moved in time onto another's switch times: a warm start for a nearby
/// problem whose optimum burns at other times (docs/moving-lander.md, "Checks from a warped
/// neighbour"). A warm-started interior-point solve keeps the switches of its start where they
/// are (the flat ridge of that section), so the start must already have them where the new
/// optimum wants them.
#include <optional>
#include <vector>

#include "lunarsite/collocation/hermite_simpson.hpp"
#include "lunarsite/collocation/trajectory.hpp"

namespace lunarsite {

/// The shape of one control's bang-bang profile, in time normalised by tf: the longest coast
/// (the control below the middle of [lo, hi]) that starts after t = 0, the first burn (the
/// control at or above the middle) before that coast, and where the coast ends.
struct BurnShape {
  double on = 0;         ///< first burn's start
  double off = 0;        ///< its end: the longest coast's start
  double coast_end = 0;  ///< the longest coast's end (1 when it lasts to tf)
};

/// `control`'s BurnShape on `samples` equal steps of time; nullopt when the control never
/// coasts after burning (no burn before a coast). Throws InvalidParameter for a bad control
/// index, an empty trajectory, hi <= lo or samples < 2.
std::optional<BurnShape> burn_shape(const CollocatedTrajectory& traj, int control, double lo, double hi,
                                    int samples = 20000);

/// `traj` and its multipliers `duals` with time moved piecewise linearly: the normalised times
/// `from` (increasing, from 0 to 1) go to `to` (increasing, from 0 to 1, the same count), and
/// the final time becomes `tf`. States, controls and multiplier densities keep their values at
/// each node. Throws InvalidParameter when the knots are not increasing from 0 to 1, differ in
/// count, or tf is not positive and finite.
struct WarpedStart {
  CollocatedTrajectory trajectory;
  CollocationDuals duals;
};
WarpedStart warp_time(const DynamicsModel& model, const CollocatedTrajectory& traj, const CollocationDuals& duals,
                      const std::vector<double>& from, const std::vector<double>& to, double tf);

}  // namespace lunarsite
