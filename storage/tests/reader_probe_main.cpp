// storage_reader_probe DB SEAT EXPECTED TIMEOUT_MS: a second process that reads the hub's
// database the way cabin-ctl does (its own read-only connection) while the test writes it.
// It counts SEAT's maintenance history in a loop until it sees EXPECTED records or TIMEOUT_MS
// passes. Prints "ready count=N" after its first read, then "done reads=R distinct=D".
// Exit: 0 done; 1 a read failed; 2 the count went backwards; 3 timeout; 4 bad arguments.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "storage/cabin_store.hpp"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s DB SEAT EXPECTED TIMEOUT_MS\n", argv[0]);
    return 4;
  }
  const std::string path = argv[1];
  const std::string seat = argv[2];
  const auto expected = static_cast<std::size_t>(std::strtoul(argv[3], nullptr, 10));
  const auto timeout = std::chrono::milliseconds(std::strtol(argv[4], nullptr, 10));
  const auto deadline = std::chrono::steady_clock::now() + timeout;

  storage::StoreOptions options;
  options.database.read_only = true;
  auto store = storage::CabinStore::open(path, options);
  if (!store.ok()) {
    std::printf("open failed: %s\n", store.to_string().c_str());
    return 1;
  }
  std::size_t last = 0;
  long reads = 0;
  long distinct = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    auto history = store->history({.seat_id = seat});
    if (!history.ok()) {
      std::printf("read failed after %ld reads: %s\n", reads, history.to_string().c_str());
      return 1;
    }
    const std::size_t count = history->size();
    if (reads > 0 && count < last) {
      std::printf("count went backwards: %zu after %zu\n", count, last);
      return 2;
    }
    if (reads == 0 || count != last) ++distinct;
    last = count;
    if (reads++ == 0) {
      std::printf("ready count=%zu\n", count);
      std::fflush(stdout);
    }
    if (count == expected) {
      std::printf("done reads=%ld distinct=%ld\n", reads, distinct);
      return 0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::printf("timeout at count=%zu after %ld reads\n", last, reads);
  return 3;
}
