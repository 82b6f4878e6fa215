#include "core/isa.hpp"

#include <cstdlib>
#include <iterator>
#include <string>
#include <string_view>

#include "core/error.hpp"

namespace celldry {
namespace {

/// Every instruction set the kernels are compiled for, narrowest first (CELLDRY_ISA's names).
constexpr KernelIsa kAllIsas[] = {KernelIsa::baseline, KernelIsa::avx2, KernelIsa::avx512};

bool cpu_has(KernelIsa isa) {
  if (isa == KernelIsa::baseline) return true;
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
  if (isa == KernelIsa::avx2) return __builtin_cpu_supports("avx2");
  if (isa == KernelIsa::avx512)
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
           __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
           __builtin_cpu_supports("avx512cd");
#endif
  return false;
}

/// "auto, " followed by the names of `isas`.
std::string allowed_names(const std::vector<KernelIsa>& isas) {
  std::string out = "auto";
  for (KernelIsa isa : isas) out += std::string(", ") + isa_name(isa);
  return out;
}

KernelIsa from_environment() {
  const char* v = std::getenv("CELLDRY_ISA");
  const std::string_view name = v ? v : "auto";
  if (name == "auto" || name.empty()) return supported_isas().back();
  for (KernelIsa isa : kAllIsas) {
    if (name != isa_name(isa)) continue;
    if (!cpu_has(isa))
      throw InputError("CELLDRY_ISA=" + std::string(name) + ": this CPU does not support it; allowed here: " +
                       allowed_names(supported_isas()));
    return isa;
  }
  throw InputError("CELLDRY_ISA=" + std::string(name) + ": unknown instruction set; allowed: " +
                   allowed_names({std::begin(kAllIsas), std::end(kAllIsas)}));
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
  std::vector<KernelIsa> out;
  for (KernelIsa isa : kAllIsas)
    if (cpu_has(isa)) out.push_back(isa);  // baseline always
  return out;
}

KernelIsa kernel_isa() { return active(); }

void set_kernel_isa(KernelIsa isa) {
  if (!cpu_has(isa)) throw InputError(std::string("instruction set ") + isa_name(isa) + " is not supported by this CPU");
  active() = isa;
}

}  // namespace celldry
