#pragma once
// --quadratures off|warm|always for the benches: OcpSolveOptions::quadratures.
#include <CLI/CLI.hpp>
#include <string>

#include "lunarsite/collocation/ocp_solver.hpp"

inline void add_quadrature_option(CLI::App& app, lunarsite::QuadratureElimination& q) {
  app.add_option_function<std::string>("--quadratures", [&q](const std::string& v) {
        q = v == "always" ? lunarsite::QuadratureElimination::kAlways
            : v == "warm" ? lunarsite::QuadratureElimination::kWarmRounds
                          : lunarsite::QuadratureElimination::kOff;
      }, "solves without the quadrature states: off, warm (re-solves with multipliers; the default), always")
      ->check(CLI::IsMember({"off", "warm", "always"}));
}
