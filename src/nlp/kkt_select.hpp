#pragma once
// Choosing the linear solver of an Ipopt run and making Ipopt's Pardiso slot hold lunarsite's
// structured KKT solver (docs/kkt-solver.md). Internal to the Ipopt adapter's solve function;
// the callers hold its Ipopt mutex.
#include <string>

#include "lunarsite/nlp/ipopt_solver.hpp"

namespace lunarsite::detail {

/// True when the structured solver is to factorise this run's KKT systems; its layout is then
/// set for this thread. `note` says why not, when the structured solver was asked for.
bool use_structured(const NlpProblem& problem, const IpoptOptions& options, std::string& note);

}  // namespace lunarsite::detail
