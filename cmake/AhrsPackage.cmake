# The Debian package: cpack -G DEB in the build directory (or `cmake --build build --target
# package`). Installs under /usr with /etc/ahrsd.conf (AhrsInstallSystem.cmake); the shared
# libraries' packages are found by dpkg-shlibdeps, the rest is declared here.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ahrsbench)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "ahrsbench maintainers <ahrsbench@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "calibrate and verify magnetometer-based heading sensors (AHRS boards)")
set(CPACK_PACKAGE_DESCRIPTION
    "ahrsd owns AHRS boards on serial ports and records every calibration run; ahrsctl controls "
    "it; magcal calibrates recordings offline with the genetic algorithm of Chekhov et al.; "
    "ahrs-emu emulates a board. Includes the board firmware images, a systemd unit and a udev "
    "rule for USB-serial adapters.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The unit needs systemd (sysusers, RuntimeDirectory); udev makes the /dev/ahrs links.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd, udev")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "qemu-system-arm")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/packaging/debian/conffiles
    ${PROJECT_SOURCE_DIR}/packaging/debian/postinst)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
