#pragma once
/// @file bearing_reach.hpp
/// The reach of a moving lander along one bearing (docs/lander-3d.md): the 3-D model
/// (Lander3dModel) in the bearing's frame, x' along the bearing and y' to its left, from the
/// lander's velocity, maximising x'(tf) subject to landing softly on the ray (y'(tf) = 0),
/// the attitude cone, the rate, thrust and fuel limits. Its maximum r(phi) is the reachable
/// footprint's extent at that bearing. Same transcription, refinement and KKT solver as the
/// planar reach (reach.hpp).
#include <Eigen/Dense>
#include <memory>
#include <optional>
#include <utility>

#include "lunarsite/collocation/ocp.hpp"
#include "lunarsite/dynamics.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/vehicle.hpp"

namespace lunarsite {

/// The attitude limits of the 3-D model (docs/moving-lander.md): the thrust axis within a cone
/// about the vertical, cos(alpha) cos(beta) >= cos(c), and, in the bearing's vertical plane, the
/// planar pitch limits on alpha = 90 deg - theta: alpha in [90 deg - theta_max, 90 deg - theta_min]
/// (alpha_limits). The cone's half-angle c is the larger of 90 deg - theta_min and theta_max -
/// 90 deg, the largest tilt those allow, so that with beta = 0 the limits are the planar ones
/// for any pitch limits (the default 70 and 110 deg give 20 deg and alpha in [-20, 20] deg). It
/// was the tighter of the two until 25 December 2026, which cut a vehicle with asymmetric
/// limits short of its planar reach on the velocity's axis.
class TiltCone final : public StateConstraint {
 public:
  explicit TiltCone(double half_angle) : cos_c_(std::cos(half_angle)), half_angle_(half_angle) {}
  static double half_angle(const VehicleParams& p);
  /// alpha's bounds, rad: {90 deg - theta_max, 90 deg - theta_min}.
  static std::pair<double, double> alpha_limits(const VehicleParams& p);
  double half_angle() const { return half_angle_; }
  int size() const override { return 1; }
  Eigen::VectorXd lower() const override { return Eigen::VectorXd::Constant(1, cos_c_); }
  Eigen::VectorXd upper() const override { return Eigen::VectorXd::Constant(1, INFINITY); }
  void eval(const double* x, double* c) const override;
  void jacobian(const double* x, Eigen::Ref<Eigen::MatrixXd> J) const override;
  void hessian(const double* x, const double* w, Eigen::Ref<Eigen::MatrixXd> H) const override;
  std::vector<std::pair<int, int>> jacobian_pattern() const override;
  std::vector<std::pair<int, int>> hessian_pattern() const override;

 private:
  double cos_c_, half_angle_;
};

/// The 3-D maximum-downrange problem at `bearing` (rad, counter-clockwise from east) for a
/// lander moving at `velocity` = (east, north, up), m/s: start at x' = y' = 0, h = h0, the
/// velocity rotated into the bearing's frame, m = m0, upright and at rest in attitude; end
/// with h = 0, zero velocity, y' = 0, upright, no rate.
/// `origin` (east, north, m) moves the ray's origin off the lander's ground point: the frame is
/// then centred there, the start is (x', y') = the ground point's position from it rotated into
/// the bearing's frame, and x'(tf) is the landing's distance from `origin` along the bearing
/// (a footprint about another point than the ground point, footprint.hpp).
OcpSpec bearing_ocp_spec(const Lander3dModel& model, double bearing, const Eigen::Vector3d& velocity,
                         const Eigen::Vector2d& origin = Eigen::Vector2d::Zero());

/// Solves it. x_max is r(bearing); the trajectory is in the bearing's frame. `previous` (a
/// solve at a nearby bearing or velocity) warm-starts it: with `reuse_mesh`, on its mesh from
/// its states, controls and multipliers, as in solve_reach; without, on the uniform first mesh
/// from its states and controls (the built-in guess replaced), refining from there.
/// The simulation check is of the 3-D model; its theta fields hold the elevation of the thrust
/// axis, asin(cos(alpha) cos(beta)), against the cone, and its q fields max(|q_alpha|, |q_beta|).
/// Throws InvalidParameter for invalid parameters or a non-finite velocity or bearing.
/// `origin`: the ray's origin (bearing_ocp_spec); x_max is measured from it.
ReachResult solve_bearing_reach(const VehicleParams& vehicle, double bearing, const Eigen::Vector3d& velocity,
                                const ReachOptions& options = {}, const ReachResult* previous = nullptr,
                                bool reuse_mesh = true, const Eigen::Vector2d& origin = Eigen::Vector2d::Zero());

/// d r / d bearing, m/rad, of a solve_bearing_reach result at `bearing` for `velocity` (and the
/// ray's `origin`), with no other solve. The bearing enters its problem only through the start
/// velocity in the bearing's frame, (vx', vy') = (cos b ve + sin b vn, -sin b ve + cos b vn), and
/// the start position (x0', y0'), rotated alike (zero without an origin), so the derivative is
/// S_vx vy' - S_vy vx' + S_x y0' - S_y x0' with S = r.initial_sensitivity (the envelope theorem;
/// docs/moving-lander.md, "Derivatives along the footprint"). NaN when the result carries no
/// sensitivity.
double bearing_derivative(const ReachResult& r, double bearing, const Eigen::Vector3d& velocity,
                          const Eigen::Vector2d& origin = Eigen::Vector2d::Zero());

/// The planar reach `planar` as the 3-D result along `bearing`, for a lander whose velocity has
/// no cross-track part there (docs/moving-lander.md): the trajectory lifted to the 3-D states
/// and controls (alpha = 90 deg - theta, q_alpha = -q, T_alpha = -T_att; nothing on the beta
/// channel), checked by the 3-D forward simulation when options.simulate, without multipliers
/// (they do not fit the 3-D transcription). It is what solve_bearing_reach returns there with
/// ReachOptions::planar_on_axis. Throws InvalidParameter when `planar` has no trajectory, or its
/// start velocity is not `velocity`'s along-track and vertical parts at `bearing`, or `velocity`
/// has a cross-track part there.
/// `origin`: the ray's origin (bearing_ocp_spec), on the track; the lift moves the planar
/// trajectory along it (x' and x_max measured from `origin`).
ReachResult lift_planar_reach(const VehicleParams& vehicle, double bearing, const Eigen::Vector3d& velocity,
                              const ReachResult& planar, const ReachOptions& options = {},
                              const Eigen::Vector2d& origin = Eigen::Vector2d::Zero());

/// The planar problem's start when `bearing` is on the axis of `velocity`: no cross-track
/// velocity there and `origin` on the track. It is what solve_bearing_reach solves there, from
/// x = 0, with ReachOptions::planar_on_axis, and lifts (lift_planar_reach); it does not depend on
/// `origin`, which only moves the result along the track. nullopt off the axis.
std::optional<PlanarStart> planar_start_on_axis(const VehicleParams& vehicle, double bearing,
                                                const Eigen::Vector3d& velocity,
                                                const Eigen::Vector2d& origin = Eigen::Vector2d::Zero());

}  // namespace lunarsite
