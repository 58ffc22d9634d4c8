// The portable parts of the Cortex-M4F ports (firmware/ports/common), compiled for the host: the
// boot-argument parser and the interrupt-to-main-loop byte ring.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "boot_args.hpp"
#include "byte_ring.hpp"

namespace {

using ahrs::port::BootArgs;
using ahrs::port::ByteRing;
using ahrs::port::parse_boot_args;

TEST(BootArgs, DefaultsWhenOnlyTheProgramName) {
  BootArgs a;
  char err[128];
  ASSERT_TRUE(parse_boot_args("ahrs-mps2", a, err, sizeof err)) << err;
  EXPECT_STREQ(a.nv, "");
  EXPECT_EQ(a.seed, 1u);
  EXPECT_STREQ(a.preset, "rouv");
  EXPECT_STREQ(a.serial, "MPS2-0001");
  EXPECT_EQ(a.boot_id, 0u);
  EXPECT_EQ(a.envelope_deg, 180u);
  ASSERT_TRUE(parse_boot_args("", a, err, sizeof err)) << err;
}

TEST(BootArgs, EveryKey) {
  BootArgs a;
  char err[128];
  ASSERT_TRUE(parse_boot_args(
      "  ahrs-mps2 nv=/tmp/a,b.bin seed=18446744073709551615 preset=paper serial=QEMU-7 "
      "boot=4294967295 envelope=3 ",
      a, err, sizeof err))
      << err;
  EXPECT_STREQ(a.nv, "/tmp/a,b.bin");
  EXPECT_EQ(a.seed, UINT64_MAX);
  EXPECT_STREQ(a.preset, "paper");
  EXPECT_STREQ(a.serial, "QEMU-7");
  EXPECT_EQ(a.boot_id, UINT32_MAX);
  EXPECT_EQ(a.envelope_deg, 3u);
  ASSERT_TRUE(parse_boot_args("x envelope=180", a, err, sizeof err)) << err;
  EXPECT_EQ(a.envelope_deg, 180u);
}

// Each bad word is named in the one-line message.
TEST(BootArgs, BadWordsAreNamed) {
  const struct {
    const char* line;
    const char* message;
  } cases[] = {
      {"x seed=12a", "boot argument 'seed=12a': not a decimal 64-bit number"},
      {"x seed=18446744073709551616", "boot argument 'seed=18446744073709551616': not a decimal"},
      {"x seed=", "boot argument 'seed=': not a decimal"},
      {"x boot=0", "boot argument 'boot=0': not a non-zero decimal 32-bit number"},
      {"x boot=4294967296", "boot argument 'boot=4294967296': not a non-zero"},
      {"x serial=1234567890123456789012345", "boot argument 'serial=1234567890123456789012345'"},
      {"x preset=", "boot argument 'preset=': empty"},
      {"x envelope=0", "boot argument 'envelope=0': not whole degrees from 1 to 180"},
      {"x envelope=181", "boot argument 'envelope=181': not whole degrees"},
      {"x envelope=2.5", "boot argument 'envelope=2.5': not whole degrees"},
      {"x colour=red", "boot argument 'colour=red': unknown key"},
      {"x nv", "boot argument 'nv': expected key=value"},
  };
  for (const auto& c : cases) {
    BootArgs a;
    char err[128];
    EXPECT_FALSE(parse_boot_args(c.line, a, err, sizeof err)) << c.line;
    EXPECT_EQ(std::string(err).rfind(c.message, 0), 0u) << c.line << " -> " << err;
  }
}

TEST(BootArgs, LongPathAcceptedUpTo255) {
  const std::string ok = "x nv=/" + std::string(254, 'p');
  const std::string too_long = "x nv=/" + std::string(255, 'p');
  BootArgs a;
  char err[128];
  EXPECT_TRUE(parse_boot_args(ok.c_str(), a, err, sizeof err)) << err;
  EXPECT_EQ(std::strlen(a.nv), 255u);
  EXPECT_FALSE(parse_boot_args(too_long.c_str(), a, err, sizeof err));
}

TEST(BootArgs, ErrorIsCutToItsBuffer) {
  BootArgs a;
  char err[16];
  EXPECT_FALSE(parse_boot_args("x colour=red", a, err, sizeof err));
  EXPECT_EQ(std::strlen(err), sizeof err - 1);
}

TEST(ByteRing, KeepsOrderAndRefusesWhenFull) {
  ByteRing<8> r;
  EXPECT_TRUE(r.empty());
  uint8_t in[10] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  EXPECT_EQ(r.push(in, 10), 7u);  // capacity N - 1
  EXPECT_EQ(r.size(), 7u);
  EXPECT_FALSE(r.push(uint8_t{99}));
  uint8_t out[10] = {};
  EXPECT_EQ(r.pop(out, 3), 3u);
  EXPECT_EQ(out[0], 1);
  EXPECT_EQ(out[2], 3);
  EXPECT_EQ(r.push(in + 7, 3), 3u);  // wraps around the end of the buffer
  EXPECT_EQ(r.pop(out, 10), 7u);
  const uint8_t want[7] = {4, 5, 6, 7, 8, 9, 10};
  EXPECT_EQ(std::memcmp(out, want, 7), 0);
  EXPECT_TRUE(r.empty());
  uint8_t b;
  EXPECT_FALSE(r.pop(b));
}

TEST(ByteRing, LongTrafficThroughASmallRing) {
  ByteRing<16> r;
  uint32_t next_in = 0, next_out = 0;
  for (int round = 0; round < 1000; ++round) {
    for (int k = 0; k < round % 13; ++k)
      if (r.push(static_cast<uint8_t>(next_in))) ++next_in;
    uint8_t b;
    for (int k = 0; k < round % 11 && r.pop(b); ++k) {
      ASSERT_EQ(b, static_cast<uint8_t>(next_out));
      ++next_out;
    }
  }
  EXPECT_EQ(next_in - next_out, r.size());
  EXPECT_GT(next_out, 3000u);
}

}  // namespace
