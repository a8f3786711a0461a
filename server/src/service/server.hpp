// The network layer of `jetsim serve`: one io thread runs a Boost.Beast HTTP/1.1 listener, the HTTP
// sessions (requests handed to Api, files streamed in 64 KiB pieces) and the WebSocket sessions (telemetry
// at each client's rate, events, command acks) — docs/server.md "Threads and queues". Beast and Asio stay
// inside server.cpp; this header shows plain types only.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "access.hpp"
#include "api.hpp"
#include "telemetry.hpp"

namespace jetsim::service {

struct ServerSettings {
  std::string bind = "127.0.0.1";
  unsigned short port = 8080;                  ///< 0: any free port (see Server::port())
  double ws_stall_timeout_s = 5.0;             ///< a WebSocket write pending longer than this closes the client
  std::size_t ws_max_queued_frames = 4;        ///< telemetry waiting per client; older frames are dropped
  std::size_t ws_max_queued_bytes = 8u << 20;  ///< acks and events waiting per client; beyond it: closed
  int ws_send_buffer_bytes = 256 * 1024;       ///< SO_SNDBUF of WebSocket sockets (bounds kernel buffering)
  int max_connections = 256;                   ///< at once; the next one gets 503 and is closed
  double header_timeout_s = 10.0;              ///< a request's headers must be complete within this
  double http_timeout_s = 30.0;                ///< read (body) and write timeout of an HTTP connection
  AccessSettings access;                       ///< --allow-origin, --allow-host (access.hpp)
};

/// True for 127.0.0.0/8, ::1 and "localhost"; false for anything else (including unparsable text).
bool isLoopbackAddress(const std::string& address);

class Server {
 public:
  /// Binds and listens (throws InputError when the address is invalid or the port is taken).
  Server(Api& api, TelemetryHub& hub, ServerSettings settings);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  unsigned short port() const;
  void start();  ///< runs the io thread
  void stop();   ///< closes the listener and every connection, joins the io thread. Idempotent.

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jetsim::service
