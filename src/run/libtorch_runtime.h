// The LibTorch this process runs against, and the check that it is the one the binary was built
// for (issue 42; docs/install.md "The trainer from the package index"). A binary built against
// the torch package of a venv (cmake/torch_from_python.cmake) finds that package's unversioned
// libtorch*.so through its RPATH; after `pip install -U torch` it would load another LibTorch
// and run with a C++ ABI it was not compiled for. `check_libtorch_runtime` refuses that.
#pragma once

#include <string>

namespace areq {

// The file of the loaded library that defines a LibTorch function, as the loader opened it
// (absolute; "" when dladdr cannot tell).
std::string loaded_libtorch();

// The torch package version ("2.16.0+cu132") from TORCH/version.py beside the folder
// TORCH/lib of `library`, or "" when `library` is not inside a torch package (Debian's
// /usr/lib/.../libtorch.so.1.13, a LibTorch zip).
std::string torch_package_version_of(const std::string& library);

// The torch package version the binary was built against, or "" for a build against another
// LibTorch (Debian's, whose soname carries its version).
std::string built_torch_package_version();

// "" when the loaded LibTorch is the one the binary was built for, else the one-line reason
// (built for torch A at PATH, loads torch B at PATH, and how to rebuild).
std::string libtorch_mismatch(const std::string& built_version, const std::string& library);

// "LibTorch X.Y.Z (headers), torch package V, loaded from PATH": for `areq --version`.
std::string libtorch_text();

// Throws ConfigError with libtorch_mismatch()'s line when it is not "".
void check_libtorch_runtime();

}  // namespace areq
