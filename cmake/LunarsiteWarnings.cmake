# Warnings are errors in project code only. Third-party headers are SYSTEM includes.
function(lunarsite_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()
