#include "objrecon/io/dynamic_library.hpp"

#include <dlfcn.h>

#include <stdexcept>

namespace objrecon::io {

DynamicLibrary DynamicLibrary::open(const std::vector<std::string>& candidates,
                                    const std::string& what) {
  if (candidates.empty())
    throw std::invalid_argument("DynamicLibrary::open: no candidates for " + what);
  std::string tried;
  for (const auto& c : candidates) {
    // RTLD_LOCAL: the library's symbols do not take part in the resolution of other objects.
    if (void* h = ::dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL)) return DynamicLibrary(h, c);
    const char* err = ::dlerror();
    tried += "\n  " + (err != nullptr ? std::string(err) : c + ": cannot be loaded");
  }
  throw std::runtime_error("cannot load " + what + "; tried:" + tried);
}

void* DynamicLibrary::symbol(const char* name) const {
  ::dlerror();  // clear
  void* p = ::dlsym(handle_, name);
  if (p == nullptr) throw std::runtime_error(path_ + ": has no symbol " + std::string(name));
  return p;
}

std::filesystem::path folder_of_object(const void* address) {
  Dl_info info{};
  if (::dladdr(address, &info) == 0 || info.dli_fname == nullptr || *info.dli_fname == '\0')
    return {};
  std::error_code ec;
  const auto p = std::filesystem::canonical(info.dli_fname, ec);
  return ec ? std::filesystem::path{} : p.parent_path();
}

}  // namespace objrecon::io
