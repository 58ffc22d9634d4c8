# cmake --install build [--prefix P]: the programs (their install() lines sit beside their
# targets), and here the firmware images, the documents, the man pages, the systemd unit, its
# sysusers.d entry, the udev rule and /etc/ahrsd.conf. Paths follow GNUInstallDirs.
#
# The system files (unit, udev rule, sysusers.d, configuration) are placed at install time, from
# the prefix given then: the .deb (cpack installs with prefix /usr) gets /etc/ahrsd.conf and a
# unit whose ExecStart is /usr/bin/ahrsd; `--prefix P` gets P/etc/ahrsd.conf and P/bin/ahrsd.
include(GNUInstallDirs)

set(AHRS_PACKAGING_DIR ${PROJECT_SOURCE_DIR}/packaging)

install(FILES ${PROJECT_SOURCE_DIR}/protocol/PROTOCOL.md ${PROJECT_SOURCE_DIR}/daemon/CONTROL.md
              ${PROJECT_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The board images of the firmware-arm sub-build, whatever ports it builds (each port's folder
# under build/arm/firmware/ports, its *.elf, *.bin and *.hex), as
# share/ahrsbench/firmware/PORT/FILE.
if(AHRS_CROSS_FIRMWARE)
  install(DIRECTORY ${CMAKE_BINARY_DIR}/arm/firmware/ports/
          DESTINATION ${CMAKE_INSTALL_DATADIR}/ahrsbench/firmware
          FILES_MATCHING PATTERN "*.elf" PATTERN "*.bin" PATTERN "*.hex"
          PATTERN "CMakeFiles" EXCLUDE)
endif()

install(CODE "
  set(AHRS_PACKAGING_DIR \"${AHRS_PACKAGING_DIR}\")
  set(AHRS_BINDIR_REL \"${CMAKE_INSTALL_BINDIR}\")
  set(AHRS_LIBDIR_SYSTEM \"lib\")
  set(AHRS_STAGE_DIR \"${CMAKE_BINARY_DIR}/packaging\")
")
install(SCRIPT ${PROJECT_SOURCE_DIR}/cmake/AhrsInstallSystem.cmake)

# Man pages: help2man from each program's --help, plus a written section (packaging/man/*.h2m),
# built with the programs and gzipped as Debian ships them.
find_program(AHRS_HELP2MAN help2man REQUIRED)
set(AHRS_MAN_DIR ${CMAKE_BINARY_DIR}/man)
set(man_pages)
# program;section;one-line description
set(ahrs_man_list
  "ahrsd|8|daemon owning AHRS boards on serial ports, recording calibration runs"
  "ahrsctl|1|control the AHRS boards through ahrsd"
  "magcal|1|offline magnetometer calibration with a genetic algorithm"
  "ahrs-emu|1|an emulated AHRS board on a pseudo-terminal")
foreach(entry ${ahrs_man_list})
  string(REPLACE "|" ";" fields "${entry}")
  list(GET fields 0 prog)
  list(GET fields 1 section)
  list(GET fields 2 name)
  if(NOT TARGET ${prog})
    continue()
  endif()
  set(include_file ${AHRS_PACKAGING_DIR}/man/${prog}.h2m)
  set(page ${AHRS_MAN_DIR}/${prog}.${section})
  # --version-string: the version from the project, whether or not the program prints one.
  add_custom_command(OUTPUT ${page}.gz
    COMMAND ${CMAKE_COMMAND} -E make_directory ${AHRS_MAN_DIR}
    COMMAND ${AHRS_HELP2MAN} --no-info --no-discard-stderr --section=${section}
            "--name=${name}" --version-string=${PROJECT_VERSION} --include=${include_file}
            --output=${page} $<TARGET_FILE:${prog}>
    COMMAND gzip -9nf ${page}
    DEPENDS ${prog} ${include_file}
    COMMENT "man page ${prog}(${section})"
    VERBATIM)
  list(APPEND man_pages ${page}.gz)
  install(FILES ${page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
endforeach()
add_custom_target(man-pages ALL DEPENDS ${man_pages})
