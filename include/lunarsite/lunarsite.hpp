#pragma once
/// @file lunarsite.hpp
/// Umbrella header of the lunarsite library.
#include "lunarsite/decision.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/geometry/tolerance.hpp"
#include "lunarsite/geometry/types.hpp"
#include "lunarsite/graph/dijkstra.hpp"
#include "lunarsite/path.hpp"
#include "lunarsite/version.hpp"

namespace lunarsite {
/// The library's version string, "MAJOR.MINOR.PATCH".
const char* version() noexcept;
}  // namespace lunarsite
