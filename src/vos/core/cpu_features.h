#pragma once
// What the CPU can run, for the stages that dispatch to an AVX2 kernel at run time
// (compose/compose.cpp, previs/ray_march.cpp): the code is built for the baseline ISA, the
// kernels carry their own target attribute, and this says whether calling them is safe.

namespace vos {

// The CPU has AVX2 (x86-64 built with GCC or Clang); false everywhere else. Cached.
bool cpu_has_avx2();

}  // namespace vos
