// libFuzzer target for the request path. An input that starts with '{' is a job request body and
// goes straight through JSON parse → envelope → schema validation → kind normalisation (fast, so
// most executions go deep). Any other input is raw HTTP bytes, sent over loopback TCP to a real
// in-process server (httplib parse → our router → handlers → the same validation), whose first
// answer must not be a 5xx. Workers are off: nothing runs.
// Build: cmake -DCABLESSAIL_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ (see scripts/test.sh).
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <thread>

#include "api/http_api.hpp"
#include "jobs/core/request.hpp"

namespace {

using namespace cablessail;

struct Harness {
  std::string dir;
  std::unique_ptr<jobs::Store> store;
  std::unique_ptr<jobs::JobService> service;
  std::unique_ptr<api::HttpApi> http;
  std::thread listener;
  int port = 0;

  Harness() {
    std::string tmpl = "/tmp/cablessail-fuzz-XXXXXX";
    dir = mkdtemp(tmpl.data());
    jobs::StoreOptions so;
    so.read_connections = 2;
    so.synchronous = "normal";
    store = std::make_unique<jobs::Store>(dir + "/fuzz.db", so);
    jobs::ServiceOptions svc;
    svc.workers = 0;
    service = std::make_unique<jobs::JobService>(*store, jobs::BuiltinKinds(), svc);
    api::ApiOptions ao;
    ao.max_body_bytes = 1 << 16;
    ao.http_threads = 4;
    ao.read_timeout_s = 1;
    ao.keep_alive_timeout_s = 1;
    http = std::make_unique<api::HttpApi>(*service, ao);
    port = http->Bind("127.0.0.1", 0);
    if (port <= 0) std::abort();
    listener = std::thread([this] { http->Listen(); });
    // libFuzzer ends with exit(): stop the server and let its threads finish the request in
    // flight before static destructors run, so none of them answers from freed memory.
    std::atexit([] { Stop(); });
  }

  static void Stop();

  std::string Send(const uint8_t* data, size_t size) const {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    std::string out;
    for (int tries = 0; connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0;
         ++tries) {
      if (tries > 100) std::abort();  // the server died: a finding
      usleep(10000);
    }
    // An incomplete request would hold the server for its 1 s read timeout; give up on the
    // answer after 100 ms instead (the request is still handled, and a crash still aborts).
    timeval tv{0, 100000};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    size_t sent = 0;
    while (sent < size) {
      const ssize_t n = send(fd, data + sent, size - sent, MSG_NOSIGNAL);
      if (n <= 0) break;
      sent += static_cast<size_t>(n);
    }
    // No half-close (httplib 0.11 drops a request whose sender shut down writing): read one
    // response by its Content-Length, or until the server gives up on an incomplete request.
    char buf[65536];
    size_t need = std::string::npos;
    ssize_t n;
    while (out.size() < need && (n = recv(fd, buf, sizeof buf, 0)) > 0) {
      out.append(buf, static_cast<size_t>(n));
      const auto header_end = out.find("\r\n\r\n");
      if (need == std::string::npos && header_end != std::string::npos) {
        const auto at = out.find("Content-Length: ");
        need = header_end + 4 +
               (at < header_end ? std::strtoul(out.c_str() + at + 16, nullptr, 10) : 0);
      }
    }
    close(fd);
    return out;
  }
};

void CheckResponse(const std::string& response) {
  // A 5xx for client bytes is a finding, as a crash is. (No answer is allowed: httplib drops
  // some malformed requests without one.)
  if (response.rfind("HTTP/1.1 ", 0) == 0 && response.size() >= 12 &&
      std::atoi(response.substr(9, 3).c_str()) >= 500) {
    std::abort();
  }
}

Harness* the_harness = nullptr;

void Harness::Stop() {
  the_harness->http->Stop();
  the_harness->listener.join();  // Listen() returns once its worker threads have finished
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Harness* harness = the_harness = new Harness();
  if (size > 0 && data[0] == '{') {
    const auto body = jobs::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
    if (!body.is_discarded()) {
      auto parsed = jobs::ParseJobRequest(body, jobs::BuiltinKinds());
      if (auto* p = std::get_if<jobs::Problem>(&parsed)) {
        if (jobs::StoredStatus(p->code) >= 500) std::abort();
        (void)p->ToJson().dump(-1, ' ', false, jobs::json::error_handler_t::replace);
      }
    }
    return 0;
  }
  CheckResponse(harness->Send(data, size));
  return 0;
}
