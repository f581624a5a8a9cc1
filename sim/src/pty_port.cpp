#include "sim/pty_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <system_error>

namespace sim {
namespace {

[[noreturn]] void throw_errno(const std::string& what) {
  throw std::system_error(errno, std::generic_category(), what);
}

}  // namespace

PtyPort::PtyPort(std::string link_path) : link_path_(std::move(link_path)) { open_pty(); }

PtyPort::~PtyPort() { unplug(); }

void PtyPort::open_pty() {
  master_fd_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (master_fd_ < 0) throw_errno("posix_openpt");
  if (::grantpt(master_fd_) != 0 || ::unlockpt(master_fd_) != 0) throw_errno("grantpt/unlockpt");
  char name[128];
  if (::ptsname_r(master_fd_, name, sizeof name) != 0) throw_errno("ptsname_r");
  slave_path_ = name;

  // Put the line in raw mode before anyone opens it, so nothing the board sends is echoed back
  // as if the host had sent it, nor turned into signals or CR/LF translations.
  const int slave = ::open(name, O_RDWR | O_NOCTTY);
  if (slave < 0) throw_errno("open " + slave_path_);
  termios tio{};
  if (::tcgetattr(slave, &tio) == 0) {
    ::cfmakeraw(&tio);
    ::tcsetattr(slave, TCSANOW, &tio);
  }
  ::close(slave);

  if (!link_path_.empty()) {
    ::unlink(link_path_.c_str());
    if (::symlink(slave_path_.c_str(), link_path_.c_str()) != 0) {
      throw_errno("symlink " + link_path_ + " -> " + slave_path_);
    }
  }
}

bool PtyPort::peer_connected() const {
  if (master_fd_ < 0) return false;
  pollfd pfd{master_fd_, POLLOUT, 0};
  if (::poll(&pfd, 1, 0) < 0) return false;
  return (pfd.revents & POLLHUP) == 0;
}

std::size_t PtyPort::write(std::span<const std::uint8_t> bytes) {
  if (!peer_connected()) return 0;
  const ssize_t n = ::write(master_fd_, bytes.data(), bytes.size());
  return n > 0 ? static_cast<std::size_t>(n) : 0;
}

std::size_t PtyPort::read(std::span<std::uint8_t> buffer) {
  if (master_fd_ < 0) return 0;
  const ssize_t n = ::read(master_fd_, buffer.data(), buffer.size());
  return n > 0 ? static_cast<std::size_t>(n) : 0;  // EAGAIN, or EIO with no slave open
}

void PtyPort::unplug() {
  if (!link_path_.empty()) ::unlink(link_path_.c_str());
  if (master_fd_ >= 0) ::close(master_fd_);
  master_fd_ = -1;
}

void PtyPort::replug() {
  if (master_fd_ < 0) open_pty();
}

}  // namespace sim
