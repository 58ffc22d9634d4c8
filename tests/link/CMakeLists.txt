# The host's board link (daemon/link) on its own: BoardLink on a pseudo-terminal against a
# scripted fake board in the test, no emulator or daemon process; BlockingClient over it.
ahrs_test(link_test SOURCES blocking_client_test.cpp board_link_test.cpp fake_board.cpp
                    link_estimator_test.cpp LIBS ahrs_link)
