#include <cstring>
#include <iostream>

#include "lunarsite/lunarsite.hpp"

int main() {
  std::cout << "lunarsite " << lunarsite::version() << "\n";
  return std::strcmp(lunarsite::version(), lunarsite::kVersion) == 0 ? 0 : 1;
}
