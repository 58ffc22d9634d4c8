// What every Cortex-M4 port uses of the core itself (ARMv7-M Architecture Reference Manual, B3):
// register access, the NVIC, the system control block and interrupt masking.
#pragma once
#include <cstdint>

namespace ahrs::port {

inline volatile uint32_t& reg(uintptr_t address) {
  return *reinterpret_cast<volatile uint32_t*>(address);
}

// System Control Space.
namespace scs {
inline constexpr uintptr_t kSysTickCtrl = 0xE000E010;  // SYST_CSR
inline constexpr uintptr_t kSysTickLoad = 0xE000E014;  // SYST_RVR
inline constexpr uintptr_t kSysTickVal = 0xE000E018;   // SYST_CVR
inline constexpr uint32_t kSysTickEnable = 1u << 0;
inline constexpr uint32_t kSysTickIntEnable = 1u << 1;
inline constexpr uint32_t kSysTickClkCore = 1u << 2;   // count the processor clock
inline constexpr uintptr_t kNvicIser = 0xE000E100;  // set-enable, one bit per line
inline constexpr uintptr_t kNvicIcer = 0xE000E180;  // clear-enable
inline constexpr uintptr_t kNvicIspr = 0xE000E200;  // set-pending
inline constexpr uintptr_t kNvicIcpr = 0xE000E280;  // clear-pending
inline constexpr uintptr_t kIcsr = 0xE000ED04;      // interrupt control and state
inline constexpr uint32_t kIcsrPendStSet = 1u << 26;  // SysTick pending
inline constexpr uint32_t kIcsrPendStClr = 1u << 25;
inline constexpr uintptr_t kAircr = 0xE000ED0C;
inline constexpr uint32_t kAircrSysReset = 0x05FA0004;  // VECTKEY + SYSRESETREQ
inline constexpr uintptr_t kCfsr = 0xE000ED28;
inline constexpr uintptr_t kHfsr = 0xE000ED2C;
inline constexpr uintptr_t kMmfar = 0xE000ED34;
inline constexpr uintptr_t kBfar = 0xE000ED38;
inline constexpr uintptr_t kCpacr = 0xE000ED88;     // coprocessor access (CP10/CP11 = the FPU)
inline constexpr uint32_t kCpacrFpuFull = 0xFu << 20;
}  // namespace scs

inline void nvic_enable(uint32_t line) { reg(scs::kNvicIser + 4 * (line / 32)) = 1u << (line % 32); }
inline void nvic_clear_pending(uint32_t line) {
  reg(scs::kNvicIcpr + 4 * (line / 32)) = 1u << (line % 32);
}
inline void nvic_set_pending(uint32_t line) {
  reg(scs::kNvicIspr + 4 * (line / 32)) = 1u << (line % 32);
}

// PRIMASK: masks every configurable interrupt. Saved and restored so critical sections nest.
inline uint32_t irq_save() {
  uint32_t primask;
  asm volatile("mrs %0, primask\n cpsid i" : "=r"(primask)::"memory");
  return primask;
}
inline void irq_restore(uint32_t primask) { asm volatile("msr primask, %0" ::"r"(primask) : "memory"); }

class CriticalSection {
 public:
  CriticalSection() : saved_(irq_save()) {}
  ~CriticalSection() { irq_restore(saved_); }
  CriticalSection(const CriticalSection&) = delete;
  CriticalSection& operator=(const CriticalSection&) = delete;

 private:
  uint32_t saved_;
};

}  // namespace ahrs::port
