//! Software prefetch: a hint that starts loading a cache line so that its miss overlaps with other
//! work. The batched loops on scenes larger than the caches use it to chain memory accesses across
//! many rays or paths (Kocberber et al. 2015, "Asynchronous memory access chaining"). A no-op off
//! x86-64, and for an index past the slice's end.

/// Starts loading the cache line that holds `slice[i]` (and the next `extra_lines` lines) into
/// every cache level.
#[inline(always)]
pub fn prefetch<T>(slice: &[T], i: usize, extra_lines: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(element) = slice.get(i) {
        let p: *const T = element;
        for line in 0..=extra_lines {
            // SAFETY: a prefetch is a hint that never faults, whatever the address.
            unsafe {
                use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
                _mm_prefetch::<_MM_HINT_T0>(p.cast::<i8>().wrapping_add(64 * line));
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (slice, i, extra_lines);
}
