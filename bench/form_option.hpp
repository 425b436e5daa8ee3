#pragma once
// --form compressed|separated, --kkt auto|structured|mumps and --kkt-early-stop true|false for the
// benches: OcpSolveOptions::form, IpoptOptions::kkt_solver and IpoptOptions::kkt_early_stop.
#include <CLI/CLI.hpp>
#include <string>

#include "lunarsite/collocation/ocp_solver.hpp"

inline void add_form_option(CLI::App& app, lunarsite::HermiteSimpsonForm& form) {
  app.add_option_function<std::string>("--form", [&form](const std::string& f) {
        form = f == "compressed" ? lunarsite::HermiteSimpsonForm::kCompressed
                                 : lunarsite::HermiteSimpsonForm::kSeparated;
      }, "Hermite-Simpson form")->check(CLI::IsMember({"compressed", "separated"}));
}

inline void add_kkt_option(CLI::App& app, lunarsite::KktSolver& kkt) {
  app.add_option_function<std::string>("--kkt", [&kkt](const std::string& k) {
        kkt = k == "mumps" ? lunarsite::KktSolver::kMumps
              : k == "structured" ? lunarsite::KktSolver::kStructured
                                  : lunarsite::KktSolver::kAuto;
      }, "KKT solver")->check(CLI::IsMember({"auto", "structured", "mumps"}));
}

// A bool option's value: CLI11 alone reads any number as a bool (2 as true).
inline CLI::Validator true_or_false() { return CLI::IsMember({"true", "false"}); }

inline void add_kkt_split_option(CLI::App& app, bool& split) {
  app.add_option("--kkt-split", split, "structured KKT solver: split elimination (true/false)")->check(true_or_false());
}

inline void add_kkt_early_stop_option(CLI::App& app, bool& early_stop) {
  app.add_option("--kkt-early-stop", early_stop,
                 "structured KKT solver: stop a factorisation Ipopt will reject once it is proven (true/false)")
      ->check(true_or_false());
}
