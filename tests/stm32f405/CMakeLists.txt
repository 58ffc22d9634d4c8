# The STM32F405 port's portable drivers on the host, against register-level models written from
# RM0090 and the chips' datasheets (flash_model.hpp).
set(port ${PROJECT_SOURCE_DIR}/firmware/ports/stm32f405)
ahrs_test(stm32_flash_nv_test SOURCES flash_nv_test.cpp ${port}/flash_nv.cpp LIBS ahrs_app)
target_include_directories(stm32_flash_nv_test PRIVATE ${port})
ahrs_test(stm32_sensors_test SOURCES sensors_test.cpp ${port}/lis3mdl.cpp ${port}/mpu6000.cpp
          ${port}/board_sensors.cpp LIBS ahrs_app)
target_include_directories(stm32_sensors_test PRIVATE ${port})
# scripts/flash's commands and refusals (--dry-run: no probe needed).
ahrs_test(stm32_flash_script_test SOURCES flash_script_test.cpp LIBS)
