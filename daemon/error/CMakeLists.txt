# The host side's one error type (ahrs/error.hpp): header-only, below every host library.
add_library(ahrs_error INTERFACE)
target_include_directories(ahrs_error INTERFACE include)
