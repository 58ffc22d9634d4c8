// The flash interface and array as FlashNv (flash_nv.hpp) reaches them on silicon: plain
// volatile word accesses.
#pragma once
#include <cstdint>

#include "flash_nv.hpp"

namespace ahrs::stm32 {

class MmioFlashBus final : public FlashBus {
 public:
  uint32_t read32(uint32_t address) override {
    return *reinterpret_cast<volatile const uint32_t*>(static_cast<uintptr_t>(address));
  }
  void write32(uint32_t address, uint32_t value) override {
    *reinterpret_cast<volatile uint32_t*>(static_cast<uintptr_t>(address)) = value;
    asm volatile("dsb" ::: "memory");
  }
};

}  // namespace ahrs::stm32
