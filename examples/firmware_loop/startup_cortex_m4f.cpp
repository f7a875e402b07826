// Minimal Cortex-M4F start-up for the firmware image: the vector table, a reset handler that
// copies .data, zeroes .bss, turns the FPU on, runs the static constructors and enters
// firmware_main() (C++ forbids calling main), and traps for
// the C++ run-time hooks this image must never reach (there is no heap and nothing is deleted).
// Symbols come from cortex_m4f.ld.
#include <cstddef>
#include <cstdint>

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
[[noreturn]] void firmware_main();
void SysTick_Handler();

[[noreturn]] void Default_Handler() {
  for (;;) __asm volatile("bkpt #0");
}

[[noreturn]] void Reset_Handler() {
  for (std::uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (std::uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
  // CPACR: full access to CP10 and CP11 (the FPU) before any floating-point instruction.
  *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u) |= (0xFu << 20);
  __asm volatile("dsb\n\tisb" ::: "memory");
  for (auto* init = __init_array_start; init < __init_array_end; ++init) (*init)();
  firmware_main();
}

// A pure virtual call would be a bug; the library's version pulls in std::terminate.
[[noreturn]] void __cxa_pure_virtual() {
  Default_Handler();
}
}

// The vtables of the trajectories (their base has a virtual destructor) reference the sized
// operator delete; nothing is ever deleted here, so it traps instead of pulling in free().
void operator delete(void*) noexcept {
  Default_Handler();
}
void operator delete(void*, std::size_t) noexcept {
  Default_Handler();
}

using Handler = void (*)();

/// Cortex-M vector table: initial stack pointer, then the 15 system exceptions (IRQs unused).
extern "C" [[gnu::section(".isr_vector"), gnu::used]] const Handler g_vector_table[16] = {
    reinterpret_cast<Handler>(&_estack),  // initial main stack pointer
    Reset_Handler,
    Default_Handler,  // NMI
    Default_Handler,  // HardFault
    Default_Handler,  // MemManage
    Default_Handler,  // BusFault
    Default_Handler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMonitor
    nullptr,
    Default_Handler,  // PendSV
    SysTick_Handler,
};
