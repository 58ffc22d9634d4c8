# Where the host build finds the Cortex-M4F images that bench/onboard and tests/qemu run under
# QEMU; included by both. Sets AHRS_FIRMWARE_ELF (mps2-an386's firmware.elf; empty: no image, the
# QEMU end-to-end tests are not registered in this build), AHRS_STM32_FIRMWARE_ELF (the
# netduinoplus2 image, firmware-qemu.elf, found the same way) and AHRS_FIRMWARE_TARGET (the target
# that builds them, or empty).
#  - A host build with the cross sub-build (AHRS_CROSS_FIRMWARE=ON, the default) uses its image,
#    build/arm/..., and builds it before anything that runs it.
#  - A build without it (e.g. the sanitizer build of scripts/test) uses -DAHRS_FIRMWARE_ELF=...,
#    or else the image of the normal build in <source>/build/arm when one exists at configure
#    time (scripts/test builds that one first).
# Sets directory-scope variables, so each user includes it (no include guard).
set(AHRS_FIRMWARE_TARGET "")
if(TARGET firmware-arm)
  set(AHRS_FIRMWARE_ELF ${CMAKE_BINARY_DIR}/arm/firmware/ports/mps2/firmware.elf)
  set(AHRS_STM32_FIRMWARE_ELF ${CMAKE_BINARY_DIR}/arm/firmware/ports/stm32f405/firmware-qemu.elf)
  set(AHRS_FIRMWARE_TARGET firmware-arm)
else()
  set(AHRS_FIRMWARE_ELF "" CACHE FILEPATH "Cortex-M4F image for the QEMU tests (cross sub-build off)")
  set(AHRS_STM32_FIRMWARE_ELF "" CACHE FILEPATH "netduinoplus2 image for the QEMU tests")
  set(default_elf ${PROJECT_SOURCE_DIR}/build/arm/firmware/ports/mps2/firmware.elf)
  set(default_stm32_elf ${PROJECT_SOURCE_DIR}/build/arm/firmware/ports/stm32f405/firmware-qemu.elf)
  if(NOT CMAKE_BINARY_DIR STREQUAL ${PROJECT_SOURCE_DIR}/build)
    if(AHRS_FIRMWARE_ELF STREQUAL "" AND EXISTS ${default_elf})
      set(AHRS_FIRMWARE_ELF ${default_elf})
    endif()
    if(AHRS_STM32_FIRMWARE_ELF STREQUAL "" AND EXISTS ${default_stm32_elf})
      set(AHRS_STM32_FIRMWARE_ELF ${default_stm32_elf})
    endif()
  endif()
  get_property(told GLOBAL PROPERTY AHRS_FIRMWARE_ELF_TOLD)
  if(NOT told)
    set_property(GLOBAL PROPERTY AHRS_FIRMWARE_ELF_TOLD ON)
    if(AHRS_FIRMWARE_ELF STREQUAL "")
      message(STATUS "No Cortex-M4F image (AHRS_CROSS_FIRMWARE=OFF, no AHRS_FIRMWARE_ELF): "
                     "the QEMU end-to-end tests are not part of this build")
    else()
      message(STATUS "QEMU tests and bench/onboard run ${AHRS_FIRMWARE_ELF}")
    endif()
  endif()
endif()
set(AHRS_RUN_QEMU ${PROJECT_SOURCE_DIR}/scripts/run-qemu)
