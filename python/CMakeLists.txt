# lunarsite's Python package (docs/python.md): the pybind11 extension _lunarsite, built by
# `pip install .` (scikit-build-core, pyproject.toml) with LUNARSITE_PYTHON=ON. The wheel holds
# the package's .py files, the extension and the two shared libraries it loads (the KKT solver
# and its Pardiso-ABI module), all in lunarsite/, found through RPATH $ORIGIN.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)
pybind11_add_module(_lunarsite src/module.cpp)
target_link_libraries(_lunarsite PRIVATE lunarsite::lunarsite)
if(TARGET lunarsite_terrain)
  target_link_libraries(_lunarsite PRIVATE lunarsite::terrain)
endif()
lunarsite_warnings(_lunarsite)
set_target_properties(_lunarsite PROPERTIES INSTALL_RPATH "$ORIGIN")
set_target_properties(lunarsite_pardiso PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS _lunarsite lunarsite_kkt LIBRARY DESTINATION lunarsite COMPONENT python)
install(TARGETS lunarsite_pardiso LIBRARY DESTINATION lunarsite COMPONENT python)
