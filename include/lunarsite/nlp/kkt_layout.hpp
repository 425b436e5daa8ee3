#pragma once
/// @file nlp/kkt_layout.hpp
/// The stage of each row of the KKT matrix that Ipopt 3.11 factorises for an NlpProblem, for
/// the structured KKT solver (docs/kkt-solver.md). Ipopt orders that matrix
///   [ x (variables that are not fixed) | s (one slack per inequality row) |
///     c (equality rows, g_l = g_u) | d (inequality rows) ],
/// each part in the problem's own order; fixed variables (z_l = z_u) are removed
/// (fixed_variable_treatment = make_parameter, Ipopt's default). A slack takes the stage of
/// its row. Should Ipopt's order ever differ, the solver sees a pattern that does not fit and
/// falls back to MUMPS: the layout decides speed, never the answer.
#include <vector>

#include "lunarsite/nlp/nlp_problem.hpp"

namespace lunarsite {

/// The KKT rows' stages (-1: border), or an empty vector when the problem has no stages.
/// With `middle`: the problem's split_stages, and the middle stage's id there (or -1).
std::vector<int> ipopt_kkt_stages(const NlpProblem& problem, int* middle = nullptr);

}  // namespace lunarsite
