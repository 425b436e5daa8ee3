#pragma once
// --form compressed|separated for the benches: OcpSolveOptions::form.
#include <CLI/CLI.hpp>
#include <string>

#include "lunarsite/collocation/ocp_solver.hpp"

inline void add_form_option(CLI::App& app, lunarsite::HermiteSimpsonForm& form) {
  app.add_option_function<std::string>("--form", [&form](const std::string& f) {
        form = f == "compressed" ? lunarsite::HermiteSimpsonForm::kCompressed
                                 : lunarsite::HermiteSimpsonForm::kSeparated;
      }, "Hermite-Simpson form")->check(CLI::IsMember({"compressed", "separated"}));
}
