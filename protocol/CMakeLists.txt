# The framed serial protocol library (see PROTOCOL.md). Depends on nothing but libc.
