#include <utility>  // before Asio (Boost 1.74 + C++20)

#include "client.hpp"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <optional>
#include <thread>

namespace jetsim::test {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace bhttp = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

tcp::endpoint loopback(unsigned short port) {
  return {net::ip::make_address("127.0.0.1"), port};
}

}  // namespace

nlohmann::json HttpResult::json() const {
  return nlohmann::json::parse(body, nullptr, false);
}

std::string HttpResult::header(const std::string& name) const {
  for (const auto& [k, v] : headers)
    if (lower(k) == lower(name)) return v;
  return "";
}

bool pollUntil(const std::function<bool()>& pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    if (pred()) return true;
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

bool pollWhileAdvancing(const std::function<bool()>& done, const std::function<double()>& progress,
                        double stall_s) {
  const auto stall = std::chrono::duration<double>(stall_s);
  double last = progress();
  auto advanced = std::chrono::steady_clock::now();
  while (true) {
    if (done()) return true;
    const auto now = std::chrono::steady_clock::now();
    const double p = progress();
    if (p != last) {
      last = p;
      advanced = now;
    } else if (now - advanced > stall) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// ---- HTTP ---------------------------------------------------------------------------------------------

struct HttpConnection::Impl {
  net::io_context ioc;
  beast::tcp_stream stream{ioc};
  beast::flat_buffer buffer;
  std::chrono::duration<double> timeout;
  bool open = false;
  unsigned short port = 0;

  bool connect() {
    boost::system::error_code result = net::error::timed_out;
    stream.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(timeout));
    stream.async_connect(loopback(port), [&](boost::system::error_code ec) { result = ec; });
    ioc.restart();
    ioc.run();
    open = !result;
    return open;
  }
};

HttpConnection::HttpConnection(unsigned short port, double timeout_s) : impl_(std::make_unique<Impl>()) {
  impl_->timeout = std::chrono::duration<double>(timeout_s);
  impl_->port = port;
  impl_->connect();
}

HttpConnection::~HttpConnection() {
  boost::system::error_code ec;
  impl_->stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  impl_->stream.socket().close(ec);
}

bool HttpConnection::open() const {
  return impl_->open;
}

HttpResult HttpConnection::request(const std::string& method, const std::string& target, const std::string& body,
                                   const Headers& headers) {
  HttpResult out;
  if (!impl_->open && !impl_->connect()) {
    out.error = "cannot connect";
    return out;
  }
  bhttp::request<bhttp::string_body> req{bhttp::string_to_verb(method), target, 11};
  if (req.method() == bhttp::verb::unknown) req.method_string(method);
  req.set(bhttp::field::host, "127.0.0.1");
  bool has_type = false;
  for (const auto& [k, v] : headers) {
    req.set(k, v);
    has_type = has_type || lower(k) == "content-type";
  }
  if (!body.empty() && !has_type) req.set(bhttp::field::content_type, "application/json");
  req.body() = body;
  req.prepare_payload();

  bhttp::response_parser<bhttp::string_body> parser;
  parser.body_limit(64u << 20);
  boost::system::error_code result = net::error::timed_out;
  Impl& impl = *impl_;
  impl.stream.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(impl.timeout));
  bhttp::async_write(impl.stream, req, [&](boost::system::error_code ec, std::size_t) {
    if (ec) {
      result = ec;
      return;
    }
    bhttp::async_read(impl.stream, impl.buffer, parser,
                      [&](boost::system::error_code ec2, std::size_t) { result = ec2; });
  });
  impl.ioc.restart();
  impl.ioc.run();
  if (result) {
    out.error = result.message();
    impl.open = false;
    boost::system::error_code ec;
    impl.stream.socket().close(ec);
    impl.buffer.clear();
    return out;
  }
  const auto& res = parser.get();
  out.status = static_cast<int>(res.result_int());
  out.body = res.body();
  for (const auto& field : res) out.headers.emplace_back(std::string(field.name_string()), std::string(field.value()));
  if (!res.keep_alive()) {
    impl.open = false;
    boost::system::error_code ec;
    impl.stream.socket().close(ec);
    impl.buffer.clear();
  }
  return out;
}

HttpResult http(unsigned short port, const std::string& method, const std::string& target, const std::string& body,
                const Headers& headers) {
  HttpConnection c(port);
  return c.request(method, target, body, headers);
}

// ---- raw sockets --------------------------------------------------------------------------------------

int connectLoopback(unsigned short port, int rcvbuf) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  if (rcvbuf > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

namespace {

bool sendAll(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::string rawExchange(unsigned short port, const std::string& bytes, double timeout_s) {
  const int fd = connectLoopback(port);
  if (fd < 0) return "";
  sendAll(fd, bytes);
  std::string answer;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  char buf[16384];
  while (std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    const int left = static_cast<int>(
        std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()).count());
    if (::poll(&p, 1, std::max(1, left)) <= 0) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    answer.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return answer;
}

int rawStatus(const std::string& answer) {
  if (answer.rfind("HTTP/1.", 0) != 0 || answer.size() < 12) return 0;
  return std::atoi(answer.substr(9, 3).c_str());
}

namespace {

std::string lowerCase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// "Name: value" lines (after the first line when `skip_first`) of a head that ends with an empty line.
Headers parseHeaderLines(const std::string& head, bool skip_first) {
  Headers out;
  std::size_t pos = 0;
  bool first = true;
  while (pos < head.size()) {
    std::size_t end = head.find("\r\n", pos);
    if (end == std::string::npos) end = head.size();
    const std::string line = head.substr(pos, end - pos);
    pos = end + 2;
    if (first && skip_first) {
      first = false;
      continue;
    }
    first = false;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string value = line.substr(colon + 1);
    while (!value.empty() && value.front() == ' ') value.erase(value.begin());
    out.emplace_back(line.substr(0, colon), value);
  }
  return out;
}

std::string headerOf(const Headers& headers, const std::string& name) {
  for (const auto& [n, v] : headers)
    if (lowerCase(n) == lowerCase(name)) return v;
  return "";
}

}  // namespace

std::string MultipartResult::header(const std::string& name) const {
  return headerOf(headers, name);
}

std::string MultipartResult::Part::header(const std::string& name) const {
  return headerOf(headers, name);
}

MultipartResult getMultipart(unsigned short port, const std::string& target, std::size_t max_parts, double timeout_s) {
  MultipartResult r;
  const int fd = connectLoopback(port);
  if (fd < 0) {
    r.error = "cannot connect";
    return r;
  }
  if (!sendAll(fd, "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")) {
    ::close(fd);
    r.error = "cannot send";
    return r;
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::string in;
  bool head_done = false, multipart = false, closed = false;
  std::optional<std::size_t> content_length;
  char buf[65536];
  while (std::chrono::steady_clock::now() < end && r.parts.size() < max_parts && !closed) {
    pollfd p{fd, POLLIN, 0};
    const int left = static_cast<int>(
        std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()).count());
    if (::poll(&p, 1, std::max(1, left)) <= 0) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      closed = true;
    } else {
      in.append(buf, static_cast<std::size_t>(n));
    }
    const auto now = std::chrono::steady_clock::now();
    if (!head_done) {
      const auto blank = in.find("\r\n\r\n");
      if (blank == std::string::npos) continue;
      head_done = true;
      r.first_byte = now;
      r.status = rawStatus(in);
      r.headers = parseHeaderLines(in.substr(0, blank + 2), true);
      in.erase(0, blank + 4);
      const std::string type = r.header("Content-Type");
      const auto b = type.find("boundary=");
      multipart = type.rfind("multipart/", 0) == 0 && b != std::string::npos;
      if (multipart) r.boundary = type.substr(b + 9);
      if (!multipart && !r.header("Content-Length").empty())
        content_length = static_cast<std::size_t>(std::stoul(r.header("Content-Length")));
    }
    if (!multipart) {
      if (content_length && in.size() >= *content_length) break;
      continue;
    }
    // parts: [CRLF] --BOUNDARY CRLF headers CRLF CRLF data(Content-Length) CRLF
    for (;;) {
      while (in.rfind("\r\n", 0) == 0) in.erase(0, 2);
      const std::string marker = "--" + r.boundary + "\r\n";
      if (in.size() < marker.size()) break;
      if (in.compare(0, marker.size(), marker) != 0) {
        r.error = "a part does not start with the boundary";
        ::close(fd);
        return r;
      }
      const auto blank = in.find("\r\n\r\n", marker.size());
      if (blank == std::string::npos) break;
      MultipartResult::Part part;
      part.headers = parseHeaderLines(in.substr(marker.size(), blank + 2 - marker.size()), false);
      const std::string length = headerOf(part.headers, "Content-Length");
      if (length.empty()) {
        r.error = "a part without Content-Length";
        ::close(fd);
        return r;
      }
      const std::size_t size = static_cast<std::size_t>(std::stoul(length));
      if (in.size() < blank + 4 + size) break;
      part.data = in.substr(blank + 4, size);
      part.received = now;
      in.erase(0, blank + 4 + size);
      r.parts.push_back(std::move(part));
      if (r.parts.size() >= max_parts) break;
    }
  }
  if (!multipart) r.body = in;
  if (!head_done) r.error = "no response head";
  ::close(fd);
  return r;
}

StalledWsClient::StalledWsClient(unsigned short port, const std::string& target) {
  fd_ = connectLoopback(port, 4096);
  if (fd_ < 0) return;
  const std::string request = "GET " + target +
                              " HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                              "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
  if (!sendAll(fd_, request)) return;
  // read the 101 answer byte by byte so that nothing after it is consumed
  std::string head;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (head.find("\r\n\r\n") == std::string::npos && std::chrono::steady_clock::now() < end) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char c = 0;
    if (::recv(fd_, &c, 1, 0) != 1) break;
    head.push_back(c);
  }
  upgraded_ = head.rfind("HTTP/1.1 101", 0) == 0;
}

StalledWsClient::~StalledWsClient() {
  if (fd_ >= 0) ::close(fd_);
}

// ---- WebSocket ----------------------------------------------------------------------------------------

struct WsClient::Impl : std::enable_shared_from_this<WsClient::Impl> {
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws{ioc};
  beast::flat_buffer buffer;
  std::thread thread;
  bool parse = true;
  mutable std::recursive_mutex mutex;  // waitFor's predicate may call ofType()
  std::vector<WsMessage> messages;
  bool connected = false, closed = false;
  std::string error;

  void read() {
    ws.async_read(buffer, [self = shared_from_this()](boost::system::error_code ec, std::size_t) {
      if (ec) {
        std::lock_guard<std::recursive_mutex> lock(self->mutex);
        self->closed = true;
        if (self->error.empty()) self->error = ec.message();
        return;
      }
      WsMessage m;
      m.text = beast::buffers_to_string(self->buffer.data());
      m.binary = self->ws.got_binary();
      self->buffer.consume(self->buffer.size());
      m.received = std::chrono::steady_clock::now();
      m.received_unix_us =
          std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
              .count();
      if (self->parse) m.json = nlohmann::json::parse(m.text, nullptr, false);
      {
        std::lock_guard<std::recursive_mutex> lock(self->mutex);
        self->messages.push_back(std::move(m));
      }
      self->read();
    });
  }
};

WsClient::WsClient(unsigned short port, const std::string& target, const Headers& headers, bool parse)
    : impl_(std::make_shared<Impl>()) {
  impl_->parse = parse;
  Impl& impl = *impl_;
  boost::system::error_code result = net::error::timed_out;
  beast::get_lowest_layer(impl.ws).expires_after(std::chrono::seconds(10));
  beast::get_lowest_layer(impl.ws).async_connect(loopback(port), [&](boost::system::error_code ec) {
    if (ec) {
      result = ec;
      return;
    }
    beast::get_lowest_layer(impl.ws).expires_never();
    impl.ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::client));
    impl.ws.set_option(websocket::stream_base::decorator([headers](websocket::request_type& req) {
      for (const auto& [k, v] : headers) req.set(k, v);
    }));
    impl.ws.read_message_max(16u << 20);
    impl.ws.async_handshake("127.0.0.1", target, [&](boost::system::error_code ec2) { result = ec2; });
  });
  impl.ioc.run();
  if (result) {
    impl.error = result.message();
    return;
  }
  impl.connected = true;
  impl.ioc.restart();
  impl.read();
  impl.thread = std::thread([self = impl_] { self->ioc.run(); });
}

WsClient::~WsClient() {
  if (impl_->thread.joinable()) {
    // weak, like send's: when the connection is already closed the thread has run out of work and the handler
    // is never run; a strong pointer kept in the Impl's own io_context would keep the Impl alive (a leak)
    net::post(impl_->ioc, [weak = std::weak_ptr<Impl>(impl_)] {
      const auto self = weak.lock();
      if (!self) return;
      boost::system::error_code ec;
      beast::get_lowest_layer(self->ws).socket().shutdown(tcp::socket::shutdown_both, ec);
      beast::get_lowest_layer(self->ws).socket().close(ec);
    });
    impl_->thread.join();
  }
}

bool WsClient::connected() const {
  return impl_->connected;
}

std::string WsClient::error() const {
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  return impl_->error;
}

bool WsClient::closed() const {
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  return impl_->closed;
}

void WsClient::send(const std::string& text) {
  net::post(impl_->ioc, [weak = std::weak_ptr<Impl>(impl_), text] {
    const auto self = weak.lock();
    if (!self) return;
    boost::system::error_code ec;
    self->ws.text(true);
    self->ws.write(net::buffer(text), ec);
  });
}

void WsClient::sendBinary(const std::string& bytes) {
  net::post(impl_->ioc, [weak = std::weak_ptr<Impl>(impl_), bytes] {
    const auto self = weak.lock();
    if (!self) return;
    boost::system::error_code ec;
    self->ws.binary(true);
    self->ws.write(net::buffer(bytes), ec);
  });
}

std::vector<WsMessage> WsClient::messages() const {
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  return impl_->messages;
}

std::size_t WsClient::count() const {
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  return impl_->messages.size();
}

/// pred over the messages, evaluated only when new ones have arrived since the last call.
std::function<bool()> WsClient::onNewMessages(const std::function<bool(const std::vector<WsMessage>&)>& pred) const {
  auto seen = std::make_shared<std::size_t>(static_cast<std::size_t>(-1));
  return [this, pred, seen] {
    if (count() == *seen) return false;  // nothing new
    *seen = count();
    std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
    return pred(impl_->messages);
  };
}

bool WsClient::waitFor(const std::function<bool(const std::vector<WsMessage>&)>& pred, double timeout_s) const {
  return pollUntil(onNewMessages(pred), timeout_s);
}

bool WsClient::waitWhileReceiving(const std::function<bool(const std::vector<WsMessage>&)>& pred,
                                  double stall_s) const {
  return pollWhileAdvancing(onNewMessages(pred), [&] { return static_cast<double>(count()); }, stall_s);
}

std::vector<nlohmann::json> WsClient::ofType(const std::string& type) const {
  std::vector<nlohmann::json> out;
  std::lock_guard<std::recursive_mutex> lock(impl_->mutex);
  for (const WsMessage& m : impl_->messages) {
    const nlohmann::json j = m.json.is_discarded() ? nlohmann::json::parse(m.text, nullptr, false) : m.json;
    if (j.is_object() && j.value("type", "") == type) out.push_back(j);
  }
  return out;
}

}  // namespace jetsim::test
