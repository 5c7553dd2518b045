#include "api/guarded_server.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <stdexcept>
#include <type_traits>

namespace cablessail::api {

namespace {

using std::chrono::milliseconds;

// Overrides httplib's per-connection loop (a private virtual; process_request and the timeouts
// are protected) with the same semantics as httplib 0.11's process_server_socket_core: serve
// while the server runs, at most keep_alive_max_count requests, each after a keep-alive wait,
// the last one answered with Connection: close; stop on a failed request or Connection: close.
template <class Base>
class Guarded final : public Base {
 public:
  template <class... Args>
  Guarded(HeadRegistry& registry, milliseconds head_timeout, Args&&... args)
      : Base(std::forward<Args>(args)...), registry_(registry), head_timeout_(head_timeout) {}

 private:
  bool process_and_close_socket(socket_t sock) override {
    SSL* ssl = nullptr;
    if constexpr (std::is_same_v<Base, httplib::SSLServer>) {
      ssl = SSL_new(this->ssl_context());
    }
    bool served = false;
    {
      HeadStream stream(sock, ssl, Timeouts(), registry_);
      const bool ready =
          ssl == nullptr || (SSL_set_accept_state(ssl), stream.Handshake(head_timeout_));
      if (ready) served = Serve(stream);
      if (ssl != nullptr && ready) SSL_shutdown(ssl);
    }  // the stream leaves the registry before the socket is closed
    if (ssl != nullptr) SSL_free(ssl);
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return served;
  }

  bool Serve(HeadStream& stream) {
    bool ret = false;
    const milliseconds idle(this->keep_alive_timeout_sec_ * 1000);
    for (size_t count = this->keep_alive_max_count_;
         this->svr_sock_ != INVALID_SOCKET && count > 0 && stream.NextRequest(idle); --count) {
      bool connection_closed = false;
      ret = this->process_request(stream, count == 1, connection_closed, nullptr);
      stream.EndHead();  // a malformed head is answered without asking for the peer
      if (!ret || connection_closed) break;
    }
    return ret;
  }

  StreamTimeouts Timeouts() const {
    const auto ms = [](time_t s, time_t us) { return milliseconds(s * 1000 + us / 1000); };
    return {ms(this->read_timeout_sec_, this->read_timeout_usec_),
            ms(this->write_timeout_sec_, this->write_timeout_usec_), head_timeout_};
  }

  HeadRegistry& registry_;
  const milliseconds head_timeout_;
};

}  // namespace

std::unique_ptr<httplib::Server> MakeGuardedServer(const ApiOptions& o, HeadRegistry& registry) {
  const milliseconds head_timeout(static_cast<long>(o.head_timeout_s * 1000));
  if (o.tls_cert.empty()) return std::make_unique<Guarded<httplib::Server>>(registry, head_timeout);
  auto tls = std::make_unique<Guarded<httplib::SSLServer>>(registry, head_timeout,
                                                           o.tls_cert.c_str(), o.tls_key.c_str());
  if (!tls->is_valid()) {
    throw std::runtime_error("cannot use TLS certificate " + o.tls_cert + " and key " + o.tls_key +
                             " (unreadable, not PEM, or they do not match)");
  }
  return tls;
}

}  // namespace cablessail::api
