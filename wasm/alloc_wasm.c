/* A break-pointer allocator for the wasm build, as in meshoptimizer's JS glue: the caller
 * (src/core) takes memory with cv_sbrk(+bytes) and gives it back with cv_sbrk(-bytes), last
 * in first out. The core itself never allocates. */
#include <stdint.h>

extern unsigned char __heap_base;
static uintptr_t brk_now = 0;

__attribute__((export_name("cv_sbrk"))) intptr_t cv_sbrk(intptr_t delta) {
    if (!brk_now) brk_now = ((uintptr_t)&__heap_base + 15u) & ~(uintptr_t)15u;
    uintptr_t old = brk_now;
    if (delta < 0 && (uintptr_t)(-delta) > old - (uintptr_t)&__heap_base) return -1;
    uintptr_t next = (old + (uintptr_t)delta + 15u) & ~(uintptr_t)15u;
    if (delta > 0 && next < old) return -1; /* wrapped */
    uintptr_t have = __builtin_wasm_memory_size(0) * 65536u;
    if (next > have) {
        uintptr_t pages = (next - have + 65535u) / 65536u;
        if (__builtin_wasm_memory_grow(0, pages) == (uintptr_t)-1) return -1;
    }
    brk_now = next;
    return (intptr_t)old;
}
