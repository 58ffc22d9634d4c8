// A station writing one batch to a results store through the spool, for the PostgreSQL tests'
// concurrent and killed writers:
//   station_store_writer TARGET SPOOL_DIR BATCH FIRST COUNT PAUSE_MS
// puts the runs BATCH-FIRST .. BATCH-(FIRST+COUNT-1), then flushes; exit 0 when nothing is left
// in the spool, 1 when some is, 2 on an error.
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "ahrs/station/spool.hpp"
#include "sample.hpp"

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s TARGET SPOOL_DIR BATCH FIRST COUNT PAUSE_MS\n", argv[0]);
    return 2;
  }
  try {
    auto store = ahrs::station::open_spooled_store(argv[1], argv[2]);
    const std::string batch = argv[3];
    const int first = std::stoi(argv[4]), count = std::stoi(argv[5]), pause = std::stoi(argv[6]);
    for (int i = first; i < first + count; ++i) {
      ahrs::station::StationResult r = ahrs::station::test::full_result(
          batch + "-" + std::to_string(i), "SN-" + std::to_string(i));
      r.batch_id = batch;
      store->put(r);
      if (pause > 0) std::this_thread::sleep_for(std::chrono::milliseconds(pause));
    }
    return store->flush() == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "station_store_writer: %s\n", e.what());
    return 2;
  }
}
