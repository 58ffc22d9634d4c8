# Sensor simulation (paper generator, emulator physics): see README.md.
