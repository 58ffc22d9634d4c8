# Host programs: magcal, ahrsd, ahrsctl and the host libraries they share.
#   error       ahrs::Error, the one exception type of the host side
#   hostcal     CSV/dataset I/O, unit conversion, JSON results, shared by magcal and the daemon
#   estimators  RLS and Levenberg-Marquardt (Eigen)
#   fastga      the host's fast, bit-identical GA (vector evaluators)
#   swing       compass swing: circular statistics, deviation coefficients, NMEA 0183
#   link        the board link (sessions, retries) shared by ahrsd and its tests
#   wmm         the World Magnetic Model (declination, expected field) for --location
#   export      the calibration as ArduPilot and PX4 parameter files and a C header
#   station     the production station: results stores (SQLite, PostgreSQL, spool), batch report
foreach(dir error wmm hostcal estimators fastga swing link export magcal ahrsd ahrsctl station)
  add_subdirectory(${dir})
endforeach()
