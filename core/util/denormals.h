// Flush-to-zero and denormals-are-zero for a float render. A value below float's
// smallest normal (1.2e-38) is no visible light, yet x86 takes a slow path for it;
// llvmpipe runs with both flags on too. New threads inherit the floating-point
// environment of the thread that creates them (pthread_create), so setting it where
// a render starts covers its workers. A double render keeps IEEE denormals: it is the
// reference, and exact to the last bit it can be.
#pragma once

#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#endif

namespace shade {

class DenormalsFlushed {
public:
    explicit DenormalsFlushed(bool on) {
#if defined(__SSE__) || defined(__x86_64__)
        if (!on) return;
        saved_ = _mm_getcsr();
        active_ = true;
        _mm_setcsr(saved_ | flush_to_zero | denormals_are_zero);
#else
        (void)on;
#endif
    }
    ~DenormalsFlushed() {
#if defined(__SSE__) || defined(__x86_64__)
        if (active_) _mm_setcsr(saved_);
#endif
    }
    DenormalsFlushed(const DenormalsFlushed&) = delete;
    DenormalsFlushed& operator=(const DenormalsFlushed&) = delete;

private:
    static constexpr unsigned flush_to_zero = 0x8000, denormals_are_zero = 0x0040;  // MXCSR bits 15 and 6
    unsigned saved_ = 0;
    bool active_ = false;
};

}  // namespace shade
