# The calibration exports (daemon/export): each format read back and applied to simulated data,
# by the library, through magcal fit --format, and ahrsctl's writer of the daemon's reply
# (its source compiled in: ahrsctl is an executable).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
ahrs_test(export_test
  SOURCES export_test.cpp magcal_export_test.cpp ahrsctl_export_test.cpp readers.cpp
          ${PROJECT_SOURCE_DIR}/daemon/ahrsctl/cmd_export.cpp
  LIBS ahrs_export ahrs_hostcal Eigen3::Eigen CLI11::CLI11)
target_include_directories(export_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/magcal
                           ${PROJECT_SOURCE_DIR}/daemon/ahrsctl)
target_compile_definitions(export_test PRIVATE MAGCAL_BIN="$<TARGET_FILE:magcal>")
add_dependencies(export_test magcal)
# GCC 12 with -fsanitize=address at -O2 warns that std::regex's own std::function "may be used
# uninitialized" inside <regex> (a false positive of the library header, not of this code);
# only in the sanitizer build, and only as a warning there.
if(AHRS_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(readers.cpp PROPERTIES COMPILE_OPTIONS -Wno-error=maybe-uninitialized)
endif()
