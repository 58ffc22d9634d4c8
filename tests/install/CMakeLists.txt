# The install: ahrsd's configuration file and --watch's stable port names (unit tests), and
# cmake --install plus the .deb end to end (install_test.sh, after the whole build).
ahrs_test(install_units_test SOURCES config_test.cpp stable_port_test.cpp LIBS ahrsd_core)
find_program(AHRS_DPKG_DEB dpkg-deb)
find_program(AHRS_SYSTEMD_ANALYZE systemd-analyze)
# Once per CI run: the sanitizer build's install would test the same files again.
if(AHRS_SANITIZE)
  return()
endif()
if(AHRS_DPKG_DEB AND AHRS_SYSTEMD_ANALYZE)
  add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh
                                ${PROJECT_BINARY_DIR} ${AHRS_CROSS_FIRMWARE})
  set_tests_properties(install PROPERTIES TIMEOUT 900)
else()
  message(WARNING "tests/install: the install test needs dpkg-deb and systemd-analyze "
                  "(scripts/setup installs them)")
endif()
