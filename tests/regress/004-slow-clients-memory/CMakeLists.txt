# It measures the daemon's resident memory: under AddressSanitizer the allocator keeps freed
# blocks in its quarantine (256 MB by default) and returns nothing to the system, so there the
# figures are ASan's, not the daemon's (a 200 MB peak, never returned). The sanitizer build still
# runs the daemon's bounded-queue code in every other daemon test.
if(NOT AHRS_SANITIZE)
  regress_daemon_test(regress_004_slow_clients_memory test.cpp)
endif()
