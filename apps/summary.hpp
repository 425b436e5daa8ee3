#pragma once
// The summary site_decider prints: what was solved, what was used, what was chosen.
#include <ostream>

#include "lunarsite/plan.hpp"

namespace site_decider {
void print_summary(std::ostream& out, const lunarsite::Mission& mission, const lunarsite::PlanResult& result);
}  // namespace site_decider
