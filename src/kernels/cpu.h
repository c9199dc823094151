#pragma once
// What the running CPU offers, for the kernels' dispatch (defined in attention.cpp).

namespace t4t::kernels::detail {

// AVX512 F, BW, DQ and VL, and FMA: what the AVX512 kernels are compiled for.
bool cpu_has_avx512();

}  // namespace t4t::kernels::detail
