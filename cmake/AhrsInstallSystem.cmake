# Run by `cmake --install` (install(SCRIPT) in AhrsInstall.cmake): the system files, placed
# from the prefix of this install. A prefix /usr (the .deb, or cmake --install --prefix /usr)
# puts the configuration in /etc, as Debian does; any other prefix P in P/etc.
set(prefix "${CMAKE_INSTALL_PREFIX}")
# A prefix ending in /usr is a system layout: /usr itself, or cpack's staging copy of it
# (<staging>/usr). Its configuration sits beside it in etc/, and at run time it is /usr.
if(prefix MATCHES "^(.*)/usr/?$")
  set(etc "${CMAKE_MATCH_1}/etc")
  set(runtime_prefix "/usr")
  set(AHRS_CONF "/etc/ahrsd.conf")
else()
  set(etc "${prefix}/etc")
  set(runtime_prefix "${prefix}")
  set(AHRS_CONF "${etc}/ahrsd.conf")
endif()
set(AHRS_BINDIR "${runtime_prefix}/${AHRS_BINDIR_REL}")
# file(INSTALL) itself puts $ENV{DESTDIR} (cpack's staging directory) before these paths.
set(dest "$ENV{DESTDIR}")

set(unit "${AHRS_STAGE_DIR}/ahrsd.service")
configure_file("${AHRS_PACKAGING_DIR}/ahrsd.service.in" "${unit}" @ONLY)
file(INSTALL "${unit}" DESTINATION "${prefix}/${AHRS_LIBDIR_SYSTEM}/systemd/system")
configure_file("${AHRS_PACKAGING_DIR}/ahrsd.sysusers" "${AHRS_STAGE_DIR}/ahrsbench.conf" COPYONLY)
file(INSTALL "${AHRS_STAGE_DIR}/ahrsbench.conf"
     DESTINATION "${prefix}/${AHRS_LIBDIR_SYSTEM}/sysusers.d")
file(INSTALL "${AHRS_PACKAGING_DIR}/70-ahrsbench.rules"
     DESTINATION "${prefix}/${AHRS_LIBDIR_SYSTEM}/udev/rules.d")
# An edited configuration is kept (dpkg does the same for the .deb's conffile).
if(EXISTS "${dest}${etc}/ahrsd.conf")
  message(STATUS "Keeping: ${dest}${etc}/ahrsd.conf")
else()
  file(INSTALL "${AHRS_PACKAGING_DIR}/ahrsd.conf" DESTINATION "${etc}")
endif()
