# The C++ dependencies that come as Python packages from the package index (pyproject.toml's
# build requirements; docs/python.md "Install"): pybind11 (its CMake files), yaml-cpp (the
# cmeel-yaml-cpp wheel: a CMake prefix under site-packages/cmeel.prefix) and nlohmann_json (the
# nlohmann-json wheel: headers only). Their prefixes go first on CMAKE_PREFIX_PATH, so that a
# system copy (Debian's libyaml-cpp-dev, pybind11-dev) is never mixed in; each one found is
# named in the configure output. Needs Python3_EXECUTABLE (scikit-build-core sets it).
if(NOT Python3_EXECUTABLE)
  message(FATAL_ERROR "AREQ_DEPS_FROM_PYTHON=ON needs -DPython3_EXECUTABLE=... (the interpreter "
                      "whose packages hold pybind11, cmeel-yaml-cpp and nlohmann-json)")
endif()

include(python_package_dir)  # areq_python_package_dir

set(missing "")
areq_python_package_dir(pybind11 pybind11_package)
if(pybind11_package AND EXISTS ${pybind11_package}/share/cmake/pybind11)
  set(pybind11_DIR ${pybind11_package}/share/cmake/pybind11 CACHE PATH "" FORCE)
else()
  list(APPEND missing "pybind11>=2.12")
endif()

# cmeel's wheels install a prefix beside the packages: SITE/cmeel.prefix.
areq_python_package_dir(cmeel cmeel_package)
get_filename_component(cmeel_prefix "${cmeel_package}/../cmeel.prefix" ABSOLUTE)
if(cmeel_package AND EXISTS ${cmeel_prefix}/lib/cmake/yaml-cpp)
  list(PREPEND CMAKE_PREFIX_PATH ${cmeel_prefix})
  set(yaml-cpp_DIR ${cmeel_prefix}/lib/cmake/yaml-cpp CACHE PATH "" FORCE)
  # The extension finds libyaml-cpp.so in the installed cmeel-yaml-cpp (a runtime dependency)
  # through its RPATH: SITE/areq/_core*.so -> SITE/cmeel.prefix/lib.
  set(AREQ_PYTHON_RPATH "$ORIGIN/../cmeel.prefix/lib")
else()
  list(APPEND missing "cmeel-yaml-cpp")
endif()

areq_python_package_dir(nlohmann_json nlohmann_package)
if(nlohmann_package AND EXISTS ${nlohmann_package}/include/nlohmann/json.hpp)
  set(AREQ_NLOHMANN_JSON_INCLUDE_DIR ${nlohmann_package}/include)
  add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED GLOBAL)
  target_include_directories(nlohmann_json::nlohmann_json INTERFACE
                             ${AREQ_NLOHMANN_JSON_INCLUDE_DIR})
  set(nlohmann_json_FOUND TRUE)
  set(nlohmann_json_DIR "(the nlohmann-json package) ")
else()
  list(APPEND missing "nlohmann-json")
endif()

if(missing)
  list(JOIN missing " " missing_text)
  message(FATAL_ERROR "AREQ_DEPS_FROM_PYTHON=ON: ${Python3_EXECUTABLE} lacks the packages "
                      "${missing_text} (pip install ${missing_text}; pip install . brings them)")
endif()
message(STATUS "C++ dependencies from the Python packages of ${Python3_EXECUTABLE}: pybind11 "
               "${pybind11_DIR}, yaml-cpp ${yaml-cpp_DIR}, nlohmann_json "
               "${AREQ_NLOHMANN_JSON_INCLUDE_DIR}")
