ahrs_test(fastga_tests SOURCES identity_test.cpp LIBS ahrs_fastga)
target_include_directories(fastga_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
