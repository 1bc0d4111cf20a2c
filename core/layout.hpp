#pragma once
// How the kernels lay their work over threads: one choice, made here, for
// every kernel.
//  - The host layout (a CPU): a thread of the pair pass takes 16 rows a call
//    and runs their contact laws in vector batches (PairPass<HostLayout>,
//    kernels/host/pair_batches.hpp); the per-particle kernels take blocks of
//    kParticleBlock = 8 particles, quiet blocks in vector lanes; the two big
//    kernels keep each thread on its home share (kernels/host/home_shares.hpp); a
//    contact table row is scanned with SSE2.
//  - The device layout (a GPU): one row, one particle a thread, plain range
//    policies, scalar scans.
// A host build takes the device layout with -DCOAGFLOW_DEVICE_LAYOUT=ON (the
// `device-layout` preset), so that the code a GPU runs runs, and is tested,
// on the host; tests/layouts_agree.py checks that both layouts give the
// same bits where they should.
//
// kHostLayout is a compile-time constant, the same on the host (which counts
// a kernel's calls) and on the device (which runs them).
// COAGFLOW_HOST_LAYOUT_CODE hides the host layout's code from device
// compilers, which cannot compile it, and from device-layout builds.
#include <type_traits>

#include "core/types.hpp"

#if defined(COAGFLOW_DEVICE_LAYOUT) || defined(__CUDA_ARCH__) || defined(__HIP_DEVICE_COMPILE__)
#define COAGFLOW_HOST_LAYOUT_CODE 0
#else
#define COAGFLOW_HOST_LAYOUT_CODE 1
#endif

namespace coagflow {

#ifdef COAGFLOW_DEVICE_LAYOUT
inline constexpr bool kHostLayout = false;
#else
inline constexpr bool kHostLayout = std::is_same<MemSpace, Kokkos::HostSpace>::value;
#endif
inline constexpr const char* kLayoutName = kHostLayout ? "host" : "device";

// The layout as a tag, for kernels that lay out their work as a type (a
// specialization per layout, e.g. PairPass): LayoutTag is the build's.
struct HostLayout {};
struct DeviceLayout {};
using LayoutTag = std::conditional_t<kHostLayout, HostLayout, DeviceLayout>;

// Particles a call of the per-particle kernels that run blocks of them in
// vector lanes on a CPU (ForceAssembly, Drift, the implicit solve's setup):
// eight (an AVX-512 vector of doubles) in the host layout, one in the
// device layout.
inline constexpr int kParticleBlock = kHostLayout ? 8 : 1;

}  // namespace coagflow
