#pragma once
/// @file simulate.hpp
/// Forward integration of xdot = f(x, u(t)) with the controls of a collocated
/// trajectory, by an adaptive Dormand-Prince 5(4) method restarted at every mesh node
/// (the control has a kink there). Independent of the collocation's state polynomials.
#include <Eigen/Dense>
#include <vector>

#include "lunarsite/collocation/trajectory.hpp"

namespace lunarsite {

struct SimulationOptions {
  double rtol = 1e-10;
  double atol = 1e-9;
  int max_steps = 2'000'000;
};

struct Simulation {
  std::vector<double> t;             ///< accepted step times
  std::vector<Eigen::VectorXd> x;    ///< states at those times
  bool completed = false;            ///< reached tf within max_steps
  Eigen::VectorXd final_state() const { return x.empty() ? Eigen::VectorXd() : x.back(); }
};

Simulation simulate(const DynamicsModel& model, const Eigen::VectorXd& x0, const CollocatedTrajectory& controls,
                    const SimulationOptions& options = {});

}  // namespace lunarsite
