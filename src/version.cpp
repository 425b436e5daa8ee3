#include "lunarsite/lunarsite.hpp"

namespace lunarsite {
const char* version() noexcept { return kVersion; }
}  // namespace lunarsite
