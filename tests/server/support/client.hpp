// Test clients for the service over loopback: HTTP (one request, or many on a keep-alive connection), a
// WebSocket client that collects every message on its own thread, raw sockets and raw bytes over them (for
// malformed requests and slow clients) and a WebSocket client that completes the handshake and then never
// reads. Beast is confined to client.cpp; this header shows plain types only.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace jetsim::test {

using Headers = std::vector<std::pair<std::string, std::string>>;

struct HttpResult {
  int status = 0;  ///< 0: no response (error says why)
  std::string body;
  Headers headers;
  std::string error;
  nlohmann::json json() const;                        ///< the body parsed (discarded value when it is not JSON)
  std::string header(const std::string& name) const;  ///< case-insensitive; "" when absent
};

/// A keep-alive HTTP/1.1 connection to 127.0.0.1:port.
class HttpConnection {
 public:
  explicit HttpConnection(unsigned short port, double timeout_s = 15.0);
  ~HttpConnection();
  HttpResult request(const std::string& method, const std::string& target, const std::string& body = "",
                     const Headers& headers = {});
  bool open() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One request on a fresh connection. JSON bodies get Content-Type: application/json unless `headers` set it.
HttpResult http(unsigned short port, const std::string& method, const std::string& target, const std::string& body = "",
                const Headers& headers = {});
inline HttpResult get(unsigned short port, const std::string& target) {
  return http(port, "GET", target);
}
inline HttpResult post(unsigned short port, const std::string& target, const nlohmann::json& body,
                       const Headers& headers = {}) {
  return http(port, "POST", target, body.dump(), headers);
}

/// A blocking TCP socket connected to 127.0.0.1:port, or -1 when the connection fails; `rcvbuf` > 0 sets its
/// receive buffer (SO_RCVBUF) first. The caller closes it.
int connectLoopback(unsigned short port, int rcvbuf = 0);

/// Sends `bytes` as they are and returns everything the server answers until it closes or `timeout_s`.
std::string rawExchange(unsigned short port, const std::string& bytes, double timeout_s = 5.0);
/// The status code of the first response line of a raw answer (0 when there is none).
int rawStatus(const std::string& answer);

/// What a multipart/x-mixed-replace GET read (an MJPEG stream): the response head and every complete part.
struct MultipartResult {
  int status = 0;  ///< 0: no response (error says why)
  Headers headers;
  std::string boundary;  ///< from the Content-Type
  std::string body;      ///< the body as received when the answer is not multipart (an error's JSON)
  struct Part {
    Headers headers;
    std::string data;
    std::chrono::steady_clock::time_point received;
    std::string header(const std::string& name) const;  ///< case-insensitive; "" when absent
  };
  std::vector<Part> parts;
  std::chrono::steady_clock::time_point first_byte;  ///< when the response head arrived
  std::string error;
  std::string header(const std::string& name) const;  ///< case-insensitive; "" when absent
};

/// GET `target` on a fresh connection and read a multipart body (each part: `--BOUNDARY`, headers with a
/// Content-Length, the data) until `max_parts` parts or `timeout_s`, then close the connection.
MultipartResult getMultipart(unsigned short port, const std::string& target, std::size_t max_parts, double timeout_s);

struct WsMessage {
  std::string text;
  nlohmann::json json;  ///< parsed on arrival when the client was asked to (else discarded)
  std::chrono::steady_clock::time_point received;
  std::int64_t received_unix_us = 0;
  bool binary = false;  ///< a binary message (the Foxglove WebSocket's data), `text` holds its bytes
};

class WsClient {
 public:
  /// Connects and completes the handshake (check connected()); `parse` parses each message on arrival.
  WsClient(unsigned short port, const std::string& target = "/ws", const Headers& headers = {}, bool parse = true);
  ~WsClient();
  bool connected() const;
  std::string error() const;
  bool closed() const;  ///< the server closed or the connection broke
  void send(const std::string& text);
  void sendBinary(const std::string& bytes);
  std::vector<WsMessage> messages() const;
  std::size_t count() const;
  /// Polls `pred` over the messages every 5 ms until it holds or `timeout_s` passes.
  bool waitFor(const std::function<bool(const std::vector<WsMessage>&)>& pred, double timeout_s) const;
  /// Like waitFor, but gives up only when no message has arrived for `stall_s` (see pollWhileAdvancing).
  bool waitWhileReceiving(const std::function<bool(const std::vector<WsMessage>&)>& pred,
                          double stall_s = 30.0) const;
  /// Messages of one type ("telemetry", "event", "ack", "error"), parsed.
  std::vector<nlohmann::json> ofType(const std::string& type) const;

 private:
  std::function<bool()> onNewMessages(const std::function<bool(const std::vector<WsMessage>&)>& pred) const;
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// Performs the WebSocket handshake on a socket with a tiny receive buffer, then never reads.
class StalledWsClient {
 public:
  explicit StalledWsClient(unsigned short port, const std::string& target = "/ws?rate_hz=100");
  ~StalledWsClient();
  bool upgraded() const { return upgraded_; }

 private:
  int fd_ = -1;
  bool upgraded_ = false;
};

/// Polls `pred` every 5 ms until it holds or `timeout_s` passes.
bool pollUntil(const std::function<bool()>& pred, double timeout_s);

/// Polls `done` every 20 ms until it holds; gives up only when `progress` (a number that grows while the run
/// advances: sim time, messages received) has not changed for `stall_s` of wall time, so a slow or
/// sanitizer build waits longer instead of failing (docs/testing.md, "Waiting in tests").
bool pollWhileAdvancing(const std::function<bool()>& done, const std::function<double()>& progress,
                        double stall_s = 30.0);

}  // namespace jetsim::test
