// Reset handler and vector table (RM0090 table 61, 82 external interrupts + 16 system).
// Copies .data, zeroes .bss, enables the FPU (the ABI is hard-float), runs static
// constructors, then ge_main().
#include <cstdint>

extern "C" {
extern std::uint32_t _data_load, _data_start, _data_end, _bss_start, _bss_end, _stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int ge_main();  // main.cpp; not "main", which ISO C++ forbids calling
void reset_handler();
void default_handler();
void usart1_irq_handler();
void tim2_irq_handler();
}

extern "C" void default_handler() {
  for (;;) {
    // An unexpected interrupt or fault: spin until the independent watchdog resets us; the
    // reset cause (IWDG) is then reported to the host in Status.
  }
}

extern "C" void reset_handler() {
  std::uint32_t* src = &_data_load;
  for (std::uint32_t* dst = &_data_start; dst < &_data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = &_bss_start; dst < &_bss_end;) *dst++ = 0;
  // CPACR: full access to CP10/CP11 before any float instruction (PM0214 4.6.1).
  *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u) |= (0xFu << 20);
  __asm volatile("dsb\n isb" ::: "memory");
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  ge_main();
  for (;;) {
  }
}

using Vector = void (*)();

namespace {
constexpr int kVectorCount = 16 + 82;

struct VectorTable {
  std::uint32_t* stack_top;
  Vector handlers[kVectorCount - 1];
};

constexpr VectorTable make_table() {
  VectorTable t{&_stack_top, {}};
  for (auto& h : t.handlers) h = default_handler;
  t.handlers[0] = reset_handler;             // 1: reset
  t.handlers[15 + 28] = tim2_irq_handler;    // IRQ 28 (entry 16 + 28): TIM2
  t.handlers[15 + 37] = usart1_irq_handler;  // IRQ 37: USART1
  return t;
}
}  // namespace

__attribute__((section(".isr_vector"), used)) const VectorTable g_vectors = make_table();

// Static objects are never destroyed on the MCU (main never returns): registering their
// destructors would only cost RAM and pull in newlib's atexit machinery.
extern "C" {
void* __dso_handle = nullptr;
int __cxa_atexit(void (*)(void*), void*, void*) {
  return 0;
}
}

// No heap on the MCU. Deleting destructors of the interface classes still name operator
// delete; defining it here keeps newlib's malloc (and sbrk) out of the image. Nothing ever
// calls it, since nothing is allocated.
void operator delete(void*) noexcept {}
void operator delete(void*, unsigned int) noexcept {}
