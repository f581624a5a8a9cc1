// A pseudo-terminal that a simulated board speaks on: the board holds the master side, the seat
// agent (or seat-link) opens the slave path as it would a real serial device.
//
//   sim::PtyPort port("/tmp/seat12C");   // creates the pty, symlinks /tmp/seat12C -> /dev/pts/N
//   port.write(bytes);                     // dropped while nobody has the slave open
//   port.unplug(); port.replug();          // the board disappears and comes back (new pts)
//
// Errors creating the pty throw std::system_error (construction only); I/O never throws.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace sim {

class PtyPort {
 public:
  // link_path: where to publish the slave's path as a symlink ("" for none).
  explicit PtyPort(std::string link_path = "");
  ~PtyPort();
  PtyPort(const PtyPort&) = delete;
  PtyPort& operator=(const PtyPort&) = delete;

  const std::string& slave_path() const { return slave_path_; }
  const std::string& link_path() const { return link_path_; }
  int master_fd() const { return master_fd_; }
  bool plugged() const { return master_fd_ >= 0; }

  // True while some process has the slave side open.
  bool peer_connected() const;
  // Non-blocking. Bytes nobody reads are dropped, as on a UART with no listener: returns the
  // number of bytes the line took (0 when unplugged, nobody listens or the buffer is full).
  std::size_t write(std::span<const std::uint8_t> bytes);
  // Non-blocking; 0 when nothing is waiting.
  std::size_t read(std::span<std::uint8_t> buffer);

  void unplug();  // closes the master and removes the symlink: the slave reads fail
  void replug();  // a new pty (new /dev/pts/N) and the symlink again

 private:
  void open_pty();

  std::string link_path_;
  std::string slave_path_;
  int master_fd_ = -1;
};

}  // namespace sim
