#include "sphheat/huge_pages.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace sphheat {

std::size_t advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__)
#ifndef MADV_COLLAPSE
#define MADV_COLLAPSE 25  // linux/mman.h since 6.1; older kernels refuse it with EINVAL
#endif
    const char* env = std::getenv("SPHHEAT_HUGE_PAGES");
    if (env != nullptr && std::strcmp(env, "0") == 0) return 0;
    constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
    const auto begin = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t first = (begin + huge - 1) & ~(huge - 1);
    const std::uintptr_t last = (begin + bytes) & ~(huge - 1);
    if (data == nullptr || last <= first) return 0;
    if (madvise(reinterpret_cast<void*>(first), last - first, MADV_COLLAPSE) != 0) return 0;
    return last - first;
#else
    (void)data;
    (void)bytes;
    return 0;
#endif
}

}  // namespace sphheat
