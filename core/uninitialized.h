// std::vector storage whose resize leaves trivial elements as they were: for the
// frame-sized arrays a parallel stage writes whole (the framebuffer, clip positions,
// projected vertices), where value-initialising would be one more single-threaded
// pass over tens of megabytes. The standard library has no such option (C++20's
// make_unique_for_overwrite covers arrays, not vectors).
#pragma once

#include <memory>
#include <new>
#include <vector>
#include <utility>

namespace shade {

template <typename T>
struct DefaultInitAllocator : std::allocator<T> {
    template <typename U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    DefaultInitAllocator() = default;
    template <typename U>
    DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

    template <typename U>
    void construct(U* p) noexcept(noexcept(::new (static_cast<void*>(p)) U)) {
        ::new (static_cast<void*>(p)) U;  // default-initialised: trivial types are left alone
    }
    template <typename U, typename... Args>
    void construct(U* p, Args&&... args) {
        std::allocator_traits<std::allocator<T>>::construct(static_cast<std::allocator<T>&>(*this), p, std::forward<Args>(args)...);
    }
};

template <typename T>
using UninitializedVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace shade
