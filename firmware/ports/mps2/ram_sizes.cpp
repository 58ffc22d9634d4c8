// Never linked into the image: one array per object README.md ("RAM on the board") quotes, of
// that object's size as the board's compiler lays it out, so the build reads the figure from
// the symbol table (print_ram_sizes.cmake) instead of someone compiling a sizeof by hand.
#include "ahrs/core/dataset.hpp"
#include "ahrs/core/ga.hpp"

extern "C" {
char ahrs_sizeof_Dataset[sizeof(ahrs::core::Dataset)];
char ahrs_sizeof_GaRun[sizeof(ahrs::core::GaRun)];
}
