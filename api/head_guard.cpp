#include "api/head_guard.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace cablessail::api {

namespace {

using Clock = std::chrono::steady_clock;

void AddressOf(const sockaddr_storage& addr, socklen_t len, std::string& ip, int& port) {
  char host[NI_MAXHOST] = {};
  if (getnameinfo(reinterpret_cast<const sockaddr*>(&addr), len, host, sizeof host, nullptr, 0,
                  NI_NUMERICHOST) == 0) {
    ip = host;
  }
  if (addr.ss_family == AF_INET) {
    port = ntohs(reinterpret_cast<const sockaddr_in&>(addr).sin_port);
  } else if (addr.ss_family == AF_INET6) {
    port = ntohs(reinterpret_cast<const sockaddr_in6&>(addr).sin6_port);
  }
}

}  // namespace

bool HeadRegistry::Begin(Ticket& ticket) {
  std::lock_guard lock(mutex_);
  if (stopping_) return false;
  ticket.position = heads_.insert(heads_.end(), &ticket);
  ticket.listed = true;
  while (heads_.size() > max_heads_) {
    Ticket* oldest = heads_.front();
    heads_.pop_front();
    oldest->listed = false;
    // The owner still holds the descriptor open (End() comes before close), so this cannot hit
    // a reused number; its pending poll or recv returns at once.
    ::shutdown(oldest->fd, SHUT_RDWR);
    ++dropped_;
  }
  return true;
}

void HeadRegistry::End(Ticket& ticket) {
  std::lock_guard lock(mutex_);
  if (!ticket.listed) return;
  heads_.erase(ticket.position);
  ticket.listed = false;
}

void HeadRegistry::StopAll() {
  std::lock_guard lock(mutex_);
  stopping_ = true;
  for (Ticket* ticket : heads_) {
    ::shutdown(ticket->fd, SHUT_RDWR);
    ticket->listed = false;
  }
  heads_.clear();
}

HeadStream::HeadStream(socket_t fd, SSL* ssl, StreamTimeouts timeouts, HeadRegistry& registry)
    : fd_(fd), ssl_(ssl), timeouts_(timeouts), registry_(registry) {
  ticket_.fd = fd;
  ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) | O_NONBLOCK);
  if (ssl_ != nullptr) SSL_set_fd(ssl_, fd_);
}

HeadStream::~HeadStream() { EndHead(); }

bool HeadStream::Handshake(std::chrono::milliseconds deadline) {
  const auto until = Clock::now() + deadline;
  if (!registry_.Begin(ticket_)) return false;
  in_head_ = true;
  for (;;) {
    const int r = SSL_accept(ssl_);
    if (r == 1) return true;
    const int error = SSL_get_error(ssl_, r);
    if (error == SSL_ERROR_WANT_READ) {
      if (!Wait(POLLIN, until)) return false;
    } else if (error == SSL_ERROR_WANT_WRITE) {
      if (!Wait(POLLOUT, until)) return false;
    } else {
      return false;
    }
  }
}

bool HeadStream::NextRequest(std::chrono::milliseconds idle) {
  if (!in_head_) {
    if (!registry_.Begin(ticket_)) return false;
    in_head_ = true;
  }
  const bool ready = Buffered() || Wait(POLLIN, Clock::now() + idle);
  head_deadline_ = Clock::now() + timeouts_.head;
  return ready;
}

void HeadStream::EndHead() const {
  if (!in_head_) return;
  in_head_ = false;
  registry_.End(ticket_);
}

bool HeadStream::Buffered() const {
  return buffer_begin_ < buffer_end_ || (ssl_ != nullptr && SSL_pending(ssl_) > 0);
}

SteadyTime HeadStream::ReadDeadline() const {
  const auto until = Clock::now() + timeouts_.read;
  return in_head_ ? std::min(until, head_deadline_) : until;
}

bool HeadStream::Wait(short events, SteadyTime until) const {
  for (;;) {
    // Rounded up: a wait never ends before `until` (read() tells the head's deadline by it).
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(until - Clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd_, events, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left.count()));
    if (r > 0) return true;  // ready, or an error or hang-up the next call reports
    if (r == 0) return false;
    if (errno != EINTR) return false;
  }
}

ssize_t HeadStream::RawRead(char* ptr, size_t size, short& want) const {
  if (ssl_ != nullptr) {
    const int n = SSL_read(ssl_, ptr, static_cast<int>(std::min<size_t>(size, 1 << 30)));
    if (n > 0) return n;
    const int error = SSL_get_error(ssl_, n);
    if (error == SSL_ERROR_ZERO_RETURN) return 0;
    if (error == SSL_ERROR_WANT_READ || error == SSL_ERROR_WANT_WRITE) {
      want = error == SSL_ERROR_WANT_READ ? POLLIN : POLLOUT;
      return kWouldBlock;
    }
    return -1;
  }
  for (;;) {
    const ssize_t n = ::recv(fd_, ptr, size, 0);
    if (n >= 0) return n;
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
    want = POLLIN;
    return kWouldBlock;
  }
}

ssize_t HeadStream::RawWrite(const char* ptr, size_t size, short& want) const {
  if (ssl_ != nullptr) {
    const int n = SSL_write(ssl_, ptr, static_cast<int>(std::min<size_t>(size, 1 << 30)));
    if (n > 0) return n;
    const int error = SSL_get_error(ssl_, n);
    if (error == SSL_ERROR_WANT_READ || error == SSL_ERROR_WANT_WRITE) {
      want = error == SSL_ERROR_WANT_READ ? POLLIN : POLLOUT;
      return kWouldBlock;
    }
    return -1;
  }
  for (;;) {
    const ssize_t n = ::send(fd_, ptr, size, MSG_NOSIGNAL);
    if (n >= 0) return n;
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
    want = POLLOUT;
    return kWouldBlock;
  }
}

bool HeadStream::is_readable() const { return Buffered() || Wait(POLLIN, ReadDeadline()); }

bool HeadStream::is_writable() const {
  if (!Wait(POLLOUT, Clock::now() + timeouts_.write)) return false;
  // As httplib: a peer that has closed is not writable (a streamed result stops early).
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, 0) <= 0) return true;
  char byte;
  return ::recv(fd_, &byte, 1, MSG_PEEK) > 0;
}

ssize_t HeadStream::read(char* ptr, size_t size) {
  if (buffer_begin_ == buffer_end_ && size < sizeof buffer_) {
    // httplib reads headers a byte at a time: fill a buffer rather than recv() per byte.
    const ssize_t n = read(buffer_, sizeof buffer_);
    if (n <= 0) return n;
    buffer_begin_ = 0;
    buffer_end_ = static_cast<size_t>(n);
  }
  if (buffer_begin_ < buffer_end_) {
    const size_t n = std::min(size, buffer_end_ - buffer_begin_);
    std::memcpy(ptr, buffer_ + buffer_begin_, n);
    buffer_begin_ += n;
    return static_cast<ssize_t>(n);
  }
  const auto until = ReadDeadline();
  for (;;) {
    short want = 0;
    const ssize_t n = RawRead(ptr, size, want);
    if (n != kWouldBlock) return n;
    if (Wait(want, until)) continue;
    // Past the head's deadline the connection ends here, as nginx's reset_timedout_connection:
    // httplib would answer the cut head with a 400 and wait for the next request on it.
    if (in_head_ && until >= head_deadline_) ::shutdown(fd_, SHUT_RDWR);
    return -1;
  }
}

ssize_t HeadStream::write(const char* ptr, size_t size) {
  const auto until = Clock::now() + timeouts_.write;
  for (;;) {
    short want = 0;
    const ssize_t n = RawWrite(ptr, size, want);
    if (n != kWouldBlock) return n;
    if (!Wait(want, until)) return -1;
  }
}

void HeadStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  EndHead();  // httplib calls this once the request line and headers are read
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getpeername(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    AddressOf(addr, len, ip, port);
  }
}

void HeadStream::get_local_ip_and_port(std::string& ip, int& port) const {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    AddressOf(addr, len, ip, port);
  }
}

}  // namespace cablessail::api
