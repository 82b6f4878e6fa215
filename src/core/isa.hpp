// Which instruction set the force kernels run with.
//
// The portable build targets baseline x86-64 (SSE2), so that one binary runs on any x86-64 CPU.
// The force kernels (src/physics/force_kernels.inc, included three times by forces.cpp) are
// compiled again for AVX2 and for AVX-512 (AVX512F/VL/DQ/BW/CD, the x86-64-v4 set), and the CPU
// picks one at run time. All give the same result bits: no fused multiply-adds
// (-ffp-contract=off), no reordered sums, and the vector square root and division are IEEE
// exact, like the scalar ones (test Forces.IdenticalForEveryKernelInstructionSet).
//
// The environment variable CELLDRY_ISA chooses one by hand: auto (default: the widest this CPU
// has), baseline, avx2 or avx512.
#pragma once
#include <vector>

namespace celldry {

enum class KernelIsa { baseline, avx2, avx512 };

/// "baseline", "avx2" or "avx512" (the names CELLDRY_ISA takes).
const char* isa_name(KernelIsa isa);

/// The instruction sets this build and this CPU can run, baseline first, widest last.
std::vector<KernelIsa> supported_isas();

/// The instruction set the kernels use now. The first call reads CELLDRY_ISA and throws
/// InputError for an unknown name or one this CPU lacks.
KernelIsa kernel_isa();

/// Makes the kernels use `isa` (tests; throws InputError if this CPU lacks it).
void set_kernel_isa(KernelIsa isa);

}  // namespace celldry
