ahrs_test(fastga_tests SOURCES identity_test.cpp LIBS ahrs_fastga)
target_include_directories(fastga_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
# The dataset download's steps (ahrs_replay), shared by ahrsd, the benches and the tests.
ahrs_test(fastga_download_test SOURCES download_test.cpp LIBS ahrs_replay)
