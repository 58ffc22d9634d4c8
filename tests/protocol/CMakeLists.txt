# Protocol library tests: CRC-32C and COBS vectors, the frame decoder against line faults,
# typed messages, the session rule, PROTOCOL.md read as test vectors, and a 10^6-frame
# randomized fault run.
ahrs_test(protocol_tests
  SOURCES crc_cobs_test.cpp decoder_test.cpp messages_test.cpp session_test.cpp
          document_test.cpp fuzz_test.cpp message_ops.cpp
  LIBS ahrs_protocol)
