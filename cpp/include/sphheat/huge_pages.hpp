#pragma once
/// \file huge_pages.hpp
/// Transparent huge pages for large arrays that are streamed every step. On this project's
/// machine (a KVM guest, THP "madvise") a TLB miss costs a two-level page walk, and the explicit
/// step on 4 KB pages took 15-25 % more CPU time than with huge pages
/// (docs/performance.md, "The step at its hardware limit").

#include <cstddef>

namespace sphheat {

/// Asks Linux to back the whole 2 MB blocks inside [data, data + bytes) with huge pages now
/// (madvise MADV_COLLAPSE, Linux >= 6.1; the pages keep their contents). Values never change;
/// where the call is not supported or fails (no huge page free), nothing happens. Disabled when
/// the environment sets SPHHEAT_HUGE_PAGES=0.
/// \returns the bytes now on huge pages (0 if none).
std::size_t advise_huge_pages(const void* data, std::size_t bytes);

}  // namespace sphheat
