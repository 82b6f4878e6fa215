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
    case KernelIsa::avx512:
#if defined(__x86_64__) && defined(__GNUC__)
      __builtin_cpu_init();
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512cd");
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
  for (KernelIsa isa : {KernelIsa::baseline, KernelIsa::avx2, KernelIsa::avx512}) {
    if (name != isa_name(isa)) continue;
    if (!cpu_has(isa)) {
      std::string here = "auto";
      for (KernelIsa ok : supported_isas()) here += std::string(", ") + isa_name(ok);
      throw InputError("CELLDRY_ISA=" + std::string(name) + ": this CPU does not support it; allowed here: " + here);
    }
    return isa;
  }
  throw InputError("CELLDRY_ISA=" + std::string(name) + ": unknown instruction set; allowed: auto, baseline, avx2, avx512");
}

KernelIsa& active() {
  static KernelIsa isa = from_environment();
  return isa;
}

}  // namespace

const char* isa_name(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::avx2:
      return "avx2";
    case KernelIsa::avx512:
      return "avx512";
    case KernelIsa::baseline:
      break;
  }
  return "baseline";
}

std::vector<KernelIsa> supported_isas() {
  std::vector<KernelIsa> out{KernelIsa::baseline};
  for (KernelIsa isa : {KernelIsa::avx2, KernelIsa::avx512})
    if (cpu_has(isa)) out.push_back(isa);
  return out;
}

KernelIsa kernel_isa() { return active(); }

void set_kernel_isa(KernelIsa isa) {
  if (!cpu_has(isa)) throw InputError(std::string("instruction set ") + isa_name(isa) + " is not supported by this CPU");
  active() = isa;
}

}  // namespace celldry
