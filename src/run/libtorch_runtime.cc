// The loaded LibTorch and its check against the build's (see libtorch_runtime.h).
#include "run/libtorch_runtime.h"

#include <ATen/Parallel.h>
#include <dlfcn.h>
#include <torch/version.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "env/scenario.h"  // ConfigError

#ifndef AREQ_TORCH_PACKAGE_VERSION
#define AREQ_TORCH_PACKAGE_VERSION ""
#endif

namespace areq {

namespace fs = std::filesystem;

std::string loaded_libtorch() {
  Dl_info info{};
  const void* symbol = reinterpret_cast<const void*>(&at::get_num_threads);
  if (dladdr(symbol, &info) == 0 || info.dli_fname == nullptr) return "";
  // The path the loader opened, not the file a symbolic link points to: its folder is the
  // torch package the library was found in.
  std::error_code ec;
  const fs::path path = fs::absolute(info.dli_fname, ec);
  return ec ? std::string(info.dli_fname) : path.lexically_normal().string();
}

std::string torch_package_version_of(const std::string& library) {
  const fs::path lib_dir = fs::path(library).parent_path();
  if (lib_dir.filename() != "lib") return "";
  std::ifstream in(lib_dir.parent_path() / "version.py");
  static const std::regex version_line(R"(^__version__\s*=\s*['"]([^'"]+)['"])");
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, m, version_line)) return m[1];
  return "";
}

std::string built_torch_package_version() { return AREQ_TORCH_PACKAGE_VERSION; }

std::string libtorch_mismatch(const std::string& built_version, const std::string& library) {
  if (built_version.empty()) return "";  // not built against a torch package
  const std::string loaded = torch_package_version_of(library);
  if (loaded == built_version) return "";
  return "areq was built against torch " + built_version + " but loads " +
         (loaded.empty() ? "a LibTorch that is no torch package's" : "torch " + loaded) + " (" +
         (library.empty() ? "an unknown file" : library) +
         "); rebuild it against the installed torch (scripts/install_trainer.sh) or install "
         "torch==" +
         built_version;
}

std::string libtorch_text() {
  const std::string library = loaded_libtorch();
  const std::string package = torch_package_version_of(library);
  return "LibTorch " + std::to_string(TORCH_VERSION_MAJOR) + "." +
         std::to_string(TORCH_VERSION_MINOR) + "." + std::to_string(TORCH_VERSION_PATCH) +
         " (headers)" + (package.empty() ? "" : ", torch package " + package) + ", loaded from " +
         (library.empty() ? "an unknown file" : library);
}

void check_libtorch_runtime() {
  const std::string reason = libtorch_mismatch(built_torch_package_version(), loaded_libtorch());
  if (!reason.empty()) throw ConfigError(reason);
}

}  // namespace areq
