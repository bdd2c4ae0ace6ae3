# LibTorch from the `torch` package of Python3_EXECUTABLE (the package index's PyTorch 2.x;
# docs/install.md "The trainer from the package index"). Makes the INTERFACE target areq_torch
# from the package's own folders, without the package's TorchConfig.cmake: its Caffe2Config.cmake
# stops without a CUDA toolkit even for a CPU build, and its find_library calls can pick a
# system LibTorch's libc10 (Debian's libtorch-dev) beside the package's. Here every library is
# a full path inside TORCH/lib, so exactly one LibTorch is linked; configure names it.
#
# Sets: AREQ_TORCH_VERSION (e.g. 2.16.0+cu132), AREQ_TORCH_LIB_DIR, AREQ_TORCH_CXX_STANDARD,
# TORCH_LIBRARIES (= areq_torch), Torch_DIR (for the summary line).
if(NOT Python3_EXECUTABLE)
  message(FATAL_ERROR "AREQ_TORCH_FROM_PYTHON=ON needs -DPython3_EXECUTABLE=... (the interpreter "
                      "whose site-packages hold torch)")
endif()

# The package folder, found without importing torch (seconds, and no CUDA initialisation).
include(python_package_dir)
areq_python_package_dir(torch torch_package)
if(NOT torch_package)
  message(FATAL_ERROR "AREQ_TORCH_FROM_PYTHON=ON: ${Python3_EXECUTABLE} has no torch package "
                      "(pip install torch)")
endif()

# torch/version.py: __version__ = '2.16.0+cu132'
set(version_file ${torch_package}/version.py)
if(NOT EXISTS ${version_file})
  message(FATAL_ERROR "torch at ${torch_package} has no version.py: not a PyTorch package")
endif()
file(STRINGS ${version_file} version_line REGEX "^__version__ *= *")
string(REGEX REPLACE "^__version__ *= *['\"]([^'\"]+)['\"].*" "\\1" AREQ_TORCH_VERSION
                     "${version_line}")
if(NOT AREQ_TORCH_VERSION MATCHES "^[0-9]+\\.[0-9]+")
  message(FATAL_ERROR "torch at ${torch_package}: cannot read __version__ from ${version_file} "
                      "(read '${version_line}')")
endif()
if(AREQ_TORCH_VERSION VERSION_LESS 2.0)
  message(FATAL_ERROR "torch ${AREQ_TORCH_VERSION} at ${torch_package}: expected torch 2.x "
                      "(pip install 'torch>=2'); LibTorch 1.13 comes from Debian (libtorch-dev)")
endif()

set(AREQ_TORCH_LIB_DIR ${torch_package}/lib)
set(include_dirs ${torch_package}/include ${torch_package}/include/torch/csrc/api/include)
foreach(dir IN LISTS include_dirs)
  if(NOT EXISTS ${dir})
    message(FATAL_ERROR "torch ${AREQ_TORCH_VERSION} at ${torch_package} has no ${dir}: this "
                        "torch ships no C++ headers")
  endif()
endforeach()

set(cpu_libs "")
foreach(name torch torch_cpu c10)
  set(lib ${AREQ_TORCH_LIB_DIR}/lib${name}.so)
  if(NOT EXISTS ${lib})
    message(FATAL_ERROR "torch ${AREQ_TORCH_VERSION} at ${torch_package} lacks ${lib}")
  endif()
  list(APPEND cpu_libs ${lib})
endforeach()
# A CUDA build of torch: libtorch_cuda.so registers the cuda device when it is loaded, and the
# binary calls nothing in it directly, so it is linked with --no-as-needed. No CUDA toolkit is
# needed to build: areq's code reaches the GPU only through LibTorch's dispatcher.
set(cuda_libs "")
if(EXISTS ${AREQ_TORCH_LIB_DIR}/libtorch_cuda.so)
  set(cuda_libs ${AREQ_TORCH_LIB_DIR}/libtorch_cuda.so)
  if(EXISTS ${AREQ_TORCH_LIB_DIR}/libc10_cuda.so)
    list(APPEND cuda_libs ${AREQ_TORCH_LIB_DIR}/libc10_cuda.so)
  endif()
endif()

# The C++ ABI and standard the package was compiled with, from the flags and compile feature
# its TorchConfig.cmake would have set.
set(torch_config ${torch_package}/share/cmake/Torch/TorchConfig.cmake)
set(abi 1)
set(AREQ_TORCH_CXX_STANDARD 17)
if(EXISTS ${torch_config})
  file(READ ${torch_config} torch_config_text)
  if(torch_config_text MATCHES "_GLIBCXX_USE_CXX11_ABI=([01])")
    set(abi ${CMAKE_MATCH_1})
  endif()
  if(torch_config_text MATCHES "cxx_std_20")
    set(AREQ_TORCH_CXX_STANDARD 20)
  endif()
endif()
if(abi STREQUAL "0")
  message(FATAL_ERROR "torch ${AREQ_TORCH_VERSION} at ${torch_package} uses the pre-C++11 ABI "
                      "(_GLIBCXX_USE_CXX11_ABI=0), which cannot link with yaml-cpp and the C++ "
                      "standard library of this compiler; use torch from the package index "
                      "(its Linux wheels use the C++11 ABI since 2.7)")
endif()

add_library(areq_torch INTERFACE)
target_include_directories(areq_torch SYSTEM INTERFACE ${include_dirs})
target_compile_definitions(areq_torch INTERFACE _GLIBCXX_USE_CXX11_ABI=1)
target_compile_features(areq_torch INTERFACE cxx_std_${AREQ_TORCH_CXX_STANDARD})
target_link_libraries(areq_torch INTERFACE ${cpu_libs})
if(cuda_libs)
  target_link_libraries(areq_torch INTERFACE "-Wl,--push-state,--no-as-needed" ${cuda_libs}
                                             "-Wl,--pop-state")
endif()
set(TORCH_LIBRARIES areq_torch)
set(Torch_DIR "${torch_package} (the torch package of ${Python3_EXECUTABLE})")
set(AREQ_TORCH_PACKAGE_DIR ${torch_package})
if(cuda_libs)
  list(TRANSFORM cuda_libs REPLACE ".*/" "" OUTPUT_VARIABLE cuda_names)
  list(JOIN cuda_names ", " cuda_names)
  set(cuda_text "with CUDA (${cuda_names} linked)")
else()
  set(cuda_text "CPU only")
endif()
message(STATUS "LibTorch: torch ${AREQ_TORCH_VERSION} at ${torch_package}, ${cuda_text}, "
               "C++${AREQ_TORCH_CXX_STANDARD}")
