#pragma once
/// @file lunarsite.hpp
/// Umbrella header of the lunarsite library.
#include "lunarsite/errors.hpp"
#include "lunarsite/version.hpp"

namespace lunarsite {
/// The library's version string, "MAJOR.MINOR.PATCH".
const char* version() noexcept;
}  // namespace lunarsite
