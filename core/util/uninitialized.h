// std::vector storage whose resize leaves trivial elements as they were: for the
// frame-sized arrays a parallel stage writes whole (the framebuffer, clip positions,
// projected vertices), where value-initialising would be one more single-threaded
// pass over tens of megabytes. The standard library has no such option (C++20's
// make_unique_for_overwrite covers arrays, not vectors).
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace shade {

/// Also aligned to a cache line: the render threads write neighbouring tiles of the
/// framebuffer, and a tile's edge must not share a line with the next tile's (with
/// malloc's 16-byte alignment every tile row's edge did, and two threads wrote it).
template <typename T>
struct DefaultInitAllocator : std::allocator<T> {
    static constexpr std::size_t alignment = 64;
    template <typename U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    DefaultInitAllocator() = default;
    template <typename U>
    DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

    /// Arrays of this size or more sit on 2 MiB pages where the kernel allows
    /// (transparent huge pages in "madvise" mode, Debian's default): their first
    /// touch then faults once per 2 MiB instead of once per 4 KiB. Measured on the
    /// 425 MB of DamagedHelmet's textures, the faults were most of building them.
    static constexpr std::size_t huge_page = std::size_t(2) << 20;

    T* allocate(std::size_t n) {
        if (n > std::size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
        const std::size_t bytes = n * sizeof(T);
        if (bytes < 2 * huge_page) return static_cast<T*>(::operator new(bytes, std::align_val_t(alignment)));
        void* p = ::operator new(bytes, std::align_val_t(huge_page));
        madvise(p, (bytes + huge_page - 1) & ~(huge_page - 1), MADV_HUGEPAGE);  // a hint: failure changes nothing
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) noexcept {
        ::operator delete(p, std::align_val_t(n * sizeof(T) < 2 * huge_page ? alignment : huge_page));
    }

    template <typename U>
    void construct(U* p) noexcept(noexcept(::new (static_cast<void*>(p)) U)) {
        ::new (static_cast<void*>(p)) U;  // default-initialised: trivial types are left alone
    }
    template <typename U, typename... Args>
    void construct(U* p, Args&&... args) {
        std::allocator_traits<std::allocator<T>>::construct(static_cast<std::allocator<T>&>(*this), p,
                                                            std::forward<Args>(args)...);
    }
};

template <typename T>
using UninitializedVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace shade
