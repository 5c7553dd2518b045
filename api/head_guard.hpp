// Slow clients against the thread-per-connection server. A request head (its request line and
// headers; on TLS the handshake before the first) must arrive within a deadline, and at most a
// cap of connections may be waiting for or reading one at once: past it the oldest are shut down
// first, so thousands of clients trickling header lines hold neither every thread nor the health
// probe.
// httplib 0.11 offers neither, so api/guarded_server.cpp serves each connection itself through
// HeadStream below (httplib still parses and answers the requests).
#pragma once

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <list>
#include <mutex>

namespace cablessail::api {

using SteadyTime = std::chrono::steady_clock::time_point;

// Connections whose request head is unfinished, oldest first.
class HeadRegistry {
 public:
  struct Ticket {
    socket_t fd = INVALID_SOCKET;
    bool listed = false;
    std::list<Ticket*>::iterator position;
  };

  explicit HeadRegistry(size_t max_heads) : max_heads_(max_heads) {}
  // Lists the ticket; past the cap, shuts the oldest listed sockets down (their owners' reads
  // then fail). False once stopping: the connection is not served.
  bool Begin(Ticket& ticket);
  void End(Ticket& ticket);  // before the owner closes the socket
  // Server stop: shuts down every listed socket (idle keep-alive ones included) and lists no more.
  void StopAll();
  size_t dropped() const { return dropped_.load(); }

 private:
  const size_t max_heads_;
  std::mutex mutex_;
  std::list<Ticket*> heads_;
  bool stopping_ = false;
  std::atomic<size_t> dropped_{0};
};

struct StreamTimeouts {
  std::chrono::milliseconds read, write, head;
};

// httplib::Stream over a non-blocking socket (plain, or TLS when ssl is set). Reads during a
// head wait until the head's deadline at most; httplib asks for the peer's address right after
// it has read the headers, which ends the head.
class HeadStream final : public httplib::Stream {
 public:
  HeadStream(socket_t fd, SSL* ssl, StreamTimeouts timeouts, HeadRegistry& registry);
  ~HeadStream() override;
  // Starts the next head and waits up to `idle` for its first byte. False: no request comes.
  bool NextRequest(std::chrono::milliseconds idle);
  // TLS: the handshake, within `deadline` (the first head then gets a deadline of its own).
  bool Handshake(std::chrono::milliseconds deadline);
  void EndHead() const;

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return fd_; }

 private:
  enum : ssize_t { kWouldBlock = -2 };
  ssize_t RawRead(char* ptr, size_t size, short& want) const;
  ssize_t RawWrite(const char* ptr, size_t size, short& want) const;
  bool Wait(short events, SteadyTime until) const;
  SteadyTime ReadDeadline() const;
  bool Buffered() const;

  socket_t fd_;
  SSL* ssl_;
  StreamTimeouts timeouts_;
  HeadRegistry& registry_;
  // Mutable: the head ends inside get_remote_ip_and_port, which httplib declares const.
  mutable HeadRegistry::Ticket ticket_;
  mutable bool in_head_ = false;
  SteadyTime head_deadline_{};
  char buffer_[4096];
  size_t buffer_begin_ = 0, buffer_end_ = 0;
};

}  // namespace cablessail::api
