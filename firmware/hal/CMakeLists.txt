# The board's hardware interfaces (hal.hpp): what the portable application is written against
# and what each port and the simulated sensors (firmware/physics) implement. Header only.
add_library(ahrs_hal INTERFACE)
target_include_directories(ahrs_hal INTERFACE include)
