#include "core/isa.hpp"

#include <cstdlib>
#include <string>
#include <string_view>

#include "core/error.hpp"

namespace celldry {
namespace {

bool cpu_has(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::baseline:
      return true;
    case KernelIsa::avx2:
#if defined(__x86_64__) && defined(__GNUC__)
      __builtin_cpu_init();
      return __builtin_cpu_supports("avx2");
#else
      return false;
#endif
  }
  return false;
}

KernelIsa from_environment() {
  const char* v = std::getenv("CELLDRY_ISA");
  const std::string_view name = v ? v : "auto";
  if (name == "auto" || name.empty()) return supported_isas().back();
  for (KernelIsa isa : {KernelIsa::baseline, KernelIsa::avx2}) {
    if (name != isa_name(isa)) continue;
    if (!cpu_has(isa))
      throw InputError("CELLDRY_ISA=" + std::string(name) + ": this CPU does not support it; allowed here: auto, baseline");
    return isa;
  }
  throw InputError("CELLDRY_ISA=" + std::string(name) + ": unknown instruction set; allowed: auto, baseline, avx2");
}

KernelIsa& active() {
  static KernelIsa isa = from_environment();
  return isa;
}

}  // namespace

const char* isa_name(KernelIsa isa) { return isa == KernelIsa::avx2 ? "avx2" : "baseline"; }

std::vector<KernelIsa> supported_isas() {
  std::vector<KernelIsa> out{KernelIsa::baseline};
  if (cpu_has(KernelIsa::avx2)) out.push_back(KernelIsa::avx2);
  return out;
}

KernelIsa kernel_isa() { return active(); }

void set_kernel_isa(KernelIsa isa) {
  if (!cpu_has(isa)) throw InputError(std::string("instruction set ") + isa_name(isa) + " is not supported by this CPU");
  active() = isa;
}

}  // namespace celldry
