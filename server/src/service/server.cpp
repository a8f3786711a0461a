// The only translation unit with Boost.Beast/Asio (compile cost: see the stack notes). Everything runs on
// one io thread; the simulation thread only posts to it (frame/event notifications, deferred replies).
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange under C++20

#include "server.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <deque>
#include <thread>
#include <unordered_map>
#include <vector>

#include "foxglove.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/session/link_poses.hpp"
#include "jetsim/telemetry/channels.hpp"

namespace jetsim::service {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

bool isLoopbackAddress(const std::string& address) {
  if (address == "localhost") return true;
  boost::system::error_code ec;
  const net::ip::address a = net::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

namespace {

class WsSession;
class FoxgloveSession;
class StreamSession;

/// Telemetry rate of every Foxglove client [frames per wall second] (docs/server.md "Foxglove WebSocket").
constexpr double kFoxgloveRateHz = 30.0;

/// What a stream's part thread and its session share.
struct StreamState {
  std::atomic<bool> stop{false};    ///< the client went away or the server stops
  std::atomic<bool> busy{false};    ///< a part is on its way to the socket (posted or being written)
  std::atomic<bool> exited{false};  ///< the part thread returned (join it)
};

struct StreamThread {
  std::thread thread;
  std::shared_ptr<StreamState> state;
};

/// State shared by every session: the Api, the hub, settings, the WebSocket registry and counters.
struct Shared {
  Api& api;
  TelemetryHub& hub;
  ServerSettings settings;
  std::unordered_map<WsSession*, std::weak_ptr<WsSession>> ws_sessions;
  std::unordered_map<FoxgloveSession*, std::weak_ptr<FoxgloveSession>> fox_sessions;
  std::string fox_session_id;  ///< serverInfo's sessionId: when this server started (µs since the epoch)
  std::unordered_map<StreamSession*, std::weak_ptr<StreamSession>> stream_sessions;
  std::vector<StreamThread> stream_threads;  ///< io thread only (joined when done, all of them at stop)
  std::atomic<long> mjpeg_skipped{0};        ///< updated by the part threads
  long connections = 0;
  long rejecting = 0;                    ///< over-limit sockets being told 503 (RejectSession)
  std::unique_ptr<AccessPolicy> access;  ///< built once the port is bound
  NetworkStats stats;
  Shared(Api& a, TelemetryHub& h, ServerSettings s) : api(a), hub(h), settings(std::move(s)) {}
};

std::string_view view(beast::string_view v) {
  return {v.data(), v.size()};
}

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// ---- WebSocket session --------------------------------------------------------------------------------

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, Shared& shared, bool authorized, double rate_hz)
      : ws_(std::move(socket)), shared_(shared), authorized_(authorized), rate_hz_(rate_hz) {
    ++shared_.connections;
  }
  ~WsSession() {
    shared_.ws_sessions.erase(this);
    --shared_.connections;
  }

  void accept(http::request<http::string_body> request) {
    request_ = std::move(request);
    beast::get_lowest_layer(ws_).expires_never();
    boost::system::error_code ec;
    beast::get_lowest_layer(ws_).socket().set_option(
        net::socket_base::send_buffer_size(shared_.settings.ws_send_buffer_bytes), ec);
    beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true), ec);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "jetsim"); }));
    ws_.read_message_max(kMaxBodyBytes);
    ws_.async_accept(request_, beast::bind_front_handler(&WsSession::onAccept, shared_from_this()));
  }

  /// Telemetry: sent when the client's token bucket allows (rate_hz tokens per second, at most 2 saved).
  bool due(Clock::time_point now) {
    if (!open_ || closing_) return false;
    const double elapsed = std::chrono::duration<double>(now - refill_).count();
    refill_ = now;
    tokens_ = std::min(2.0, tokens_ + elapsed * rate_hz_);
    return tokens_ >= 1.0;
  }
  void sendFrame(const std::shared_ptr<const std::string>& frame, std::uint64_t seq) {
    if (seq == last_seq_) return;
    last_seq_ = seq;
    tokens_ -= 1.0;
    // drop the oldest waiting telemetry (never the one being written, never acks or events)
    std::size_t waiting = 0;
    for (std::size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i) waiting += queue_[i].telemetry ? 1 : 0;
    if (waiting >= shared_.settings.ws_max_queued_frames) {
      for (std::size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i) {
        if (queue_[i].telemetry) {
          queued_bytes_ -= queue_[i].text->size();
          queue_.erase(queue_.begin() + static_cast<std::ptrdiff_t>(i));
          ++shared_.stats.ws_frames_dropped;
          break;
        }
      }
    }
    push(frame, true);
  }
  void sendCritical(std::shared_ptr<const std::string> text) {
    if (!open_ || closing_) return;
    push(std::move(text), false);
    if (queued_bytes_ > shared_.settings.ws_max_queued_bytes) closeStalled();
  }
  /// Closes the client when one write has been pending longer than the stall timeout.
  void checkStall(Clock::time_point now) {
    if (writing_ && !closing_ && now - write_started_ > seconds(shared_.settings.ws_stall_timeout_s)) closeStalled();
  }
  void hardClose() {
    closing_ = true;
    boost::system::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

 private:
  struct Out {
    std::shared_ptr<const std::string> text;
    bool telemetry = false;
  };

  void onAccept(boost::system::error_code ec) {
    if (ec) return;
    open_ = true;
    refill_ = Clock::now();
    tokens_ = 1.0;
    shared_.ws_sessions.emplace(this, weak_from_this());
    nlohmann::json hello = {{"type", "event"},
                            {"version", kProtocolVersion},
                            {"kind", "connected"},
                            {"rate_hz", rate_hz_},
                            {"authorized", authorized_}};
    sendCritical(std::make_shared<const std::string>(hello.dump(-1, ' ', false, kReplaceInvalidUtf8)));
    read();
  }

  void read() { ws_.async_read(buffer_, beast::bind_front_handler(&WsSession::onRead, shared_from_this())); }

  void onRead(boost::system::error_code ec, std::size_t) {
    if (ec) {
      open_ = false;
      return;  // closed, too big (Beast answers 1009) or broken: the session ends with its last handler
    }
    std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (!ws_.got_text()) text = "";  // binary frames are not part of the protocol
    std::weak_ptr<WsSession> weak = weak_from_this();
    net::any_io_executor executor = ws_.get_executor();
    shared_.api.handleWsMessage(text, authorized_, rate_hz_, [weak, executor](std::string reply) {
      net::post(executor, [weak, message = std::make_shared<const std::string>(std::move(reply))] {
        if (auto self = weak.lock()) self->sendCritical(message);
      });
    });
    read();
  }

  void push(std::shared_ptr<const std::string> text, bool telemetry) {
    queued_bytes_ += text->size();
    queue_.push_back({std::move(text), telemetry});
    write();
  }

  void write() {
    if (writing_ || queue_.empty() || closing_) return;
    writing_ = true;
    write_started_ = Clock::now();
    ws_.text(true);
    ws_.async_write(net::buffer(*queue_.front().text),
                    beast::bind_front_handler(&WsSession::onWrite, shared_from_this()));
  }

  void onWrite(boost::system::error_code ec, std::size_t) {
    writing_ = false;
    if (!queue_.empty()) {
      if (queue_.front().telemetry) ++shared_.stats.ws_frames_sent;
      queued_bytes_ -= queue_.front().text->size();
      queue_.pop_front();
    }
    if (ec) {
      open_ = false;
      queue_.clear();
      return;
    }
    write();
  }

  void closeStalled() {
    if (closing_) return;
    ++shared_.stats.ws_closed_stalled;
    boost::system::error_code ec;  // reset at once: the unsent bytes are for a client that does not read
    beast::get_lowest_layer(ws_).socket().set_option(net::socket_base::linger(true, 0), ec);
    hardClose();
  }

  websocket::stream<beast::tcp_stream> ws_;
  http::request<http::string_body> request_;
  Shared& shared_;
  bool authorized_ = false;
  double rate_hz_ = kDefaultRateHz;
  beast::flat_buffer buffer_;
  std::deque<Out> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false, open_ = false, closing_ = false;
  Clock::time_point write_started_, refill_;
  double tokens_ = 1.0;
  std::uint64_t last_seq_ = 0;
};

// ---- Foxglove WebSocket session (/foxglove) -----------------------------------------------------------
//
// The protocol's rules live in foxglove.cpp (ClientState); this class moves its bytes. Message data goes out at
// kFoxgloveRateHz through a token bucket like /ws; a data message is the 13-byte header of this client's
// subscription and a payload shared by every client, written as one WebSocket message of two buffers.

class FoxgloveSession : public std::enable_shared_from_this<FoxgloveSession> {
 public:
  FoxgloveSession(tcp::socket socket, Shared& shared, bool authorized, std::string subprotocol)
      : ws_(std::move(socket)), shared_(shared), authorized_(authorized), subprotocol_(std::move(subprotocol)) {
    ++shared_.connections;
  }
  ~FoxgloveSession() {
    shared_.fox_sessions.erase(this);
    --shared_.connections;
  }

  void accept(http::request<http::string_body> request) {
    request_ = std::move(request);
    beast::get_lowest_layer(ws_).expires_never();
    boost::system::error_code ec;
    beast::get_lowest_layer(ws_).socket().set_option(
        net::socket_base::send_buffer_size(shared_.settings.ws_send_buffer_bytes), ec);
    beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true), ec);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([protocol = subprotocol_](websocket::response_type& res) {
      res.set(http::field::server, "jetsim");
      res.set(http::field::sec_websocket_protocol, protocol);  // the one the client offered (spec: must select)
    }));
    ws_.read_message_max(kMaxBodyBytes);
    ws_.async_accept(request_, beast::bind_front_handler(&FoxgloveSession::onAccept, shared_from_this()));
  }

  const foxglove::ClientState& state() const { return state_; }
  std::uint64_t lastSeq() const { return last_seq_; }

  /// Frames: due when the token bucket allows (kFoxgloveRateHz tokens per second, at most 2 saved).
  bool due(Clock::time_point now) {
    if (!open_ || closing_) return false;
    const double elapsed = std::chrono::duration<double>(now - refill_).count();
    refill_ = now;
    tokens_ = std::min(2.0, tokens_ + elapsed * kFoxgloveRateHz);
    return tokens_ >= 1.0;
  }
  void frameSent(std::uint64_t seq) {
    last_seq_ = seq;
    tokens_ -= 1.0;
  }

  /// One message data on a channel: frames may be dropped for a slow client (the oldest waiting), events never.
  void sendData(std::uint32_t subscription, std::uint64_t timestamp_ns, std::shared_ptr<const std::string> payload,
                bool droppable) {
    if (!open_ || closing_) return;
    if (droppable) {
      std::size_t waiting = 0;
      for (std::size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i) waiting += queue_[i].droppable ? 1 : 0;
      if (waiting >= shared_.settings.ws_max_queued_frames * 3) {  // three frame channels per frame
        for (std::size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i) {
          if (queue_[i].droppable) {
            queued_bytes_ -= queue_[i].payload->size();
            queue_.erase(queue_.begin() + static_cast<std::ptrdiff_t>(i));
            ++shared_.stats.ws_frames_dropped;
            break;
          }
        }
      }
    }
    Out out;
    out.payload = std::move(payload);
    out.header = foxglove::messageDataHeader(subscription, timestamp_ns);
    out.has_header = true;
    out.binary = true;
    out.droppable = droppable;
    push(std::move(out));
  }
  void sendMessage(foxglove::Outgoing message) {
    if (!open_ || closing_) return;
    Out out;
    out.payload = std::make_shared<const std::string>(std::move(message.data));
    out.binary = message.binary;
    push(std::move(out));
  }
  void checkStall(Clock::time_point now) {
    if (writing_ && !closing_ && now - write_started_ > seconds(shared_.settings.ws_stall_timeout_s)) closeStalled();
  }
  void hardClose() {
    closing_ = true;
    boost::system::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

 private:
  struct Out {
    std::shared_ptr<const std::string> payload;
    std::array<char, foxglove::kMessageDataHeaderBytes> header{};
    bool has_header = false, binary = false, droppable = false;
  };

  void onAccept(boost::system::error_code ec) {
    if (ec) return;
    open_ = true;
    refill_ = Clock::now();
    tokens_ = 1.0;
    shared_.fox_sessions.emplace(this, weak_from_this());
    for (foxglove::Outgoing& m : foxglove::ClientState::hello("jetsim", shared_.fox_session_id))
      sendMessage(std::move(m));
    read();
  }

  void read() { ws_.async_read(buffer_, beast::bind_front_handler(&FoxgloveSession::onRead, shared_from_this())); }

  void onRead(boost::system::error_code ec, std::size_t) {
    if (ec) {
      open_ = false;
      return;  // closed, too big (Beast answers 1009) or broken
    }
    const std::string data = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    std::vector<foxglove::Outgoing> replies;
    std::optional<foxglove::ServiceCall> call;
    try {
      call = state_.handle(data, ws_.got_binary(), replies);
    } catch (const std::exception& e) {  // a bug must not take the io thread down
      replies.push_back({false, foxglove::status(foxglove::Level::Error, std::string("internal error: ") + e.what())});
    }
    for (foxglove::Outgoing& m : replies) sendMessage(std::move(m));
    if (call) runServiceCall(std::move(*call));
    read();
  }

  /// The REST command behind the service, with the REST token rule: the upgrade's header or the call's token.
  void runServiceCall(foxglove::ServiceCall call) {
    const bool authorized = authorized_ || (!call.token.empty() && shared_.api.authorized("Bearer " + call.token));
    std::weak_ptr<FoxgloveSession> weak = weak_from_this();
    net::any_io_executor executor = ws_.get_executor();
    auto pending = std::make_shared<foxglove::ServiceCall>(std::move(call));
    shared_.api.command(pending->resource, pending->body, authorized, [weak, executor, pending](HttpReply reply) {
      auto answer =
          std::make_shared<foxglove::Outgoing>(foxglove::answerServiceCall(*pending, reply.status, reply.body));
      net::post(executor, [weak, answer] {
        if (auto self = weak.lock()) self->sendMessage(std::move(*answer));
      });
    });
  }

  void push(Out out) {
    queued_bytes_ += out.payload->size();
    queue_.push_back(std::move(out));
    if (queued_bytes_ > shared_.settings.ws_max_queued_bytes) return closeStalled();
    write();
  }

  void write() {
    if (writing_ || queue_.empty() || closing_) return;
    writing_ = true;
    write_started_ = Clock::now();
    Out& out = queue_.front();
    ws_.binary(out.binary);
    auto done = beast::bind_front_handler(&FoxgloveSession::onWrite, shared_from_this());
    if (out.has_header) {
      // the header is copied out of the queue: dropping a waiting frame may move the queue's elements
      writing_header_ = out.header;
      const std::array<net::const_buffer, 2> buffers = {net::buffer(writing_header_), net::buffer(*out.payload)};
      ws_.async_write(buffers, std::move(done));
    } else {
      ws_.async_write(net::buffer(*out.payload), std::move(done));
    }
  }

  void onWrite(boost::system::error_code ec, std::size_t) {
    writing_ = false;
    if (!queue_.empty()) {
      if (queue_.front().droppable) ++shared_.stats.ws_frames_sent;
      queued_bytes_ -= queue_.front().payload->size();
      queue_.pop_front();
    }
    if (ec) {
      open_ = false;
      queue_.clear();
      return;
    }
    write();
  }

  void closeStalled() {
    if (closing_) return;
    ++shared_.stats.ws_closed_stalled;
    boost::system::error_code ec;  // reset at once: the unsent bytes are for a client that does not read
    beast::get_lowest_layer(ws_).socket().set_option(net::socket_base::linger(true, 0), ec);
    hardClose();
  }

  websocket::stream<beast::tcp_stream> ws_;
  http::request<http::string_body> request_;
  Shared& shared_;
  bool authorized_ = false;
  std::string subprotocol_;
  foxglove::ClientState state_;
  std::array<char, foxglove::kMessageDataHeaderBytes> writing_header_{};
  beast::flat_buffer buffer_;
  std::deque<Out> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false, open_ = false, closing_ = false;
  Clock::time_point write_started_, refill_;
  double tokens_ = 1.0;
  std::uint64_t last_seq_ = 0;
};

/// The channels' encoded messages of the hub's latest frame, encoded on the io thread at most once per frame
/// and channel, whatever the number of clients (docs/server.md "Foxglove WebSocket").
class FoxglovePublisher {
 public:
  /// Loads the latest frame (false before the first one); a new run rebuilds the encoder and the kinematics.
  bool load(const TelemetryHub& hub) {
    std::shared_ptr<const RunInfo> run;
    if (!hub.latest(frame_, meta_, run) || !run || !run->model) return false;
    if (run != run_) {
      run_ = run;
      encoder_ = std::make_unique<telemetry::ChannelEncoder>(*run->model,
                                                             telemetry::ChannelRun{run->run_id, run->scenario_name});
      poses_ = std::make_unique<session::LinkPoses>(*run->model);
      for (auto& c : cached_) c = {};
      poses_seq_ = 0;
    }
    return true;
  }
  const FrameMeta& meta() const { return meta_; }
  std::uint64_t timestampNs() const { return telemetry::simTimeNs(frame_.t); }

  /// The payload of a frame channel for the loaded frame.
  std::shared_ptr<const std::string> payload(telemetry::Channel channel) {
    Cached& c = cached_[static_cast<std::size_t>(channel)];
    if (c.text && c.seq == meta_.seq) return c.text;
    if (channel != telemetry::Channel::Telemetry && poses_seq_ != meta_.seq) {
      link_poses_ = poses_->compute(frame_);
      poses_seq_ = meta_.seq;
    }
    switch (channel) {
      case telemetry::Channel::Telemetry:
        encoder_->telemetry(frame_, buffer_);
        break;
      case telemetry::Channel::Tf:
        encoder_->frameTransforms(frame_.t, link_poses_, buffer_);
        break;
      case telemetry::Channel::Scene:
        encoder_->sceneUpdate(frame_, link_poses_, buffer_);
        break;
      case telemetry::Channel::Events:
        return nullptr;
    }
    c.seq = meta_.seq;
    c.text = std::make_shared<const std::string>(buffer_);
    return c.text;
  }

  /// An event for /events (its JSON as the hub has it), nullptr when it is not an object.
  std::shared_ptr<const std::string> event(const std::string& text) {
    if (!telemetry::ChannelEncoder::event(text, buffer_)) return nullptr;
    return std::make_shared<const std::string>(buffer_);
  }

 private:
  struct Cached {
    std::uint64_t seq = 0;
    std::shared_ptr<const std::string> text;
  };
  std::shared_ptr<const RunInfo> run_;
  std::unique_ptr<telemetry::ChannelEncoder> encoder_;
  std::unique_ptr<session::LinkPoses> poses_;
  telemetry::TelemetryFrame frame_;
  FrameMeta meta_;
  std::span<const SE3> link_poses_;
  std::uint64_t poses_seq_ = 0;
  std::string buffer_;
  std::array<Cached, telemetry::kChannelCount> cached_{};
};

// ---- multipart stream (GET /api/stream.mjpg) ----------------------------------------------------------
//
// The response header goes out with no length (the body ends when the connection does). A part thread of
// the stream's own waits for the next part (PartStream::next blocks, e.g. in LiveRenderer::waitNext) and
// posts it to the io thread, which writes it; while one part is being written the next ones are skipped,
// so a slow client never queues more than one part and never holds up the others. A read that ends (the
// client closed) or a failed write stops the thread; so does the server's stop.

class StreamSession : public std::enable_shared_from_this<StreamSession> {
 public:
  StreamSession(tcp::socket socket, Shared& shared, std::shared_ptr<PartStream> source)
      : socket_(std::move(socket)),
        shared_(shared),
        source_(std::move(source)),
        state_(std::make_shared<StreamState>()) {
    ++shared_.connections;
  }
  ~StreamSession() {
    state_->stop = true;
    shared_.stream_sessions.erase(this);
    --shared_.connections;
  }

  void start(std::string header) {
    shared_.stream_sessions.emplace(this, weak_from_this());
    boost::system::error_code ec;
    socket_.set_option(tcp::no_delay(true), ec);
    socket_.set_option(net::socket_base::send_buffer_size(shared_.settings.ws_send_buffer_bytes), ec);
    header_ = std::make_shared<const std::string>(std::move(header));
    writing_ = true;
    write_started_ = Clock::now();
    net::async_write(socket_, net::buffer(*header_),
                     [self = shared_from_this()](boost::system::error_code e, std::size_t) {
                       self->writing_ = false;
                       if (e) return self->close();
                       self->startThread();
                       self->read();
                     });
  }

  void writePart(std::shared_ptr<const std::string> part) {
    if (state_->stop) {
      state_->busy = false;
      return;
    }
    writing_ = true;
    write_started_ = Clock::now();
    net::async_write(socket_, net::buffer(*part),
                     [self = shared_from_this(), part](boost::system::error_code e, std::size_t) {
                       self->writing_ = false;
                       self->state_->busy = false;
                       if (e) return self->close();
                       ++self->shared_.stats.mjpeg_parts_sent;
                     });
  }

  /// Closes the client when one write has been pending longer than the HTTP timeout.
  void checkStall(Clock::time_point now) {
    if (writing_ && now - write_started_ > seconds(shared_.settings.http_timeout_s)) close();
  }

  void close() {
    state_->stop = true;
    boost::system::error_code ec;
    socket_.shutdown(tcp::socket::shutdown_both, ec);
    socket_.close(ec);
  }

 private:
  void startThread() {
    std::weak_ptr<StreamSession> weak = weak_from_this();
    net::any_io_executor executor = socket_.get_executor();
    std::shared_ptr<StreamState> state = state_;
    Shared* shared = &shared_;
    std::thread t([state, shared, executor, weak, source = std::move(source_)]() mutable {
      while (!state->stop) {
        std::string part = source->next(std::chrono::milliseconds(250));
        if (part.empty() || state->stop) continue;
        if (state->busy.exchange(true)) {
          ++shared->mjpeg_skipped;
          continue;
        }
        net::post(executor, [weak, state, p = std::make_shared<const std::string>(std::move(part))] {
          if (auto self = weak.lock()) {
            self->writePart(p);
          } else {
            state->busy = false;
          }
        });
      }
      source.reset();  // a replaced renderer held only by this stream is joined here, not on the io thread
      state->exited = true;
    });
    shared_.stream_threads.push_back({std::move(t), state_});
  }

  /// Whatever the client sends is discarded; the read ends when it closes the connection.
  void read() {
    socket_.async_read_some(net::buffer(discard_),
                            [self = shared_from_this()](boost::system::error_code e, std::size_t) {
                              if (e) return self->close();
                              self->read();
                            });
  }

  tcp::socket socket_;
  Shared& shared_;
  std::shared_ptr<PartStream> source_;
  std::shared_ptr<StreamState> state_;
  std::shared_ptr<const std::string> header_;
  std::array<char, 1024> discard_{};
  bool writing_ = false;
  Clock::time_point write_started_;
};

// ---- over the connection limit -----------------------------------------------------------------------
//
// One more connection than --max-connections: a 503 goes out, then what the client sends is read and dropped
// for at most a second (closing on unread bytes would reset the connection and lose the answer), then the
// socket closes. At most 64 of these at once; beyond, a socket is closed at once.

class RejectSession : public std::enable_shared_from_this<RejectSession> {
 public:
  RejectSession(tcp::socket socket, Shared& shared) : stream_(std::move(socket)), shared_(shared) {
    ++shared_.rejecting;
  }
  ~RejectSession() { --shared_.rejecting; }

  void start() {
    const std::string body =
        errorJson({503, "too_many_connections",
                   "at most " + std::to_string(shared_.settings.max_connections) +
                       " connections at a time; try again later",
                   ""})
            .dump();
    text_ = "HTTP/1.1 503 Service Unavailable\r\nServer: jetsim\r\nContent-Type: application/json\r\n"
            "Retry-After: 1\r\nConnection: close\r\nContent-Length: " +
            std::to_string(body.size()) + "\r\n\r\n" + body;
    stream_.expires_after(std::chrono::seconds(1));
    net::async_write(stream_, net::buffer(text_), [self = shared_from_this()](boost::system::error_code ec, std::size_t) {
      if (ec) return;
      boost::system::error_code ignored;
      self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      self->drain();
    });
  }

 private:
  void drain() {
    stream_.async_read_some(net::buffer(discard_), [self = shared_from_this()](boost::system::error_code ec, std::size_t) {
      if (!ec) self->drain();
    });
  }

  beast::tcp_stream stream_;
  Shared& shared_;
  std::string text_;
  std::array<char, 4096> discard_{};
};

// ---- HTTP session -------------------------------------------------------------------------------------

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, Shared& shared) : stream_(std::move(socket)), shared_(shared) {
    ++shared_.connections;
  }
  ~HttpSession() {
    if (file_) std::fclose(file_);
    if (!upgraded_) --shared_.connections;
  }

  void start() { readRequest(); }

 private:
  // The headers must be complete within --header-timeout-s (slowloris), counted from the end of the previous
  // answer on a kept-alive connection; the body then has the HTTP timeout.
  void readRequest() {
    parser_.emplace();
    parser_->body_limit(kMaxBodyBytes);
    parser_->header_limit(16 * 1024);
    stream_.expires_after(seconds(shared_.settings.header_timeout_s));
    http::async_read_header(stream_, buffer_, *parser_,
                            [self = shared_from_this()](boost::system::error_code ec, std::size_t n) {
                              if (ec || self->parser_->is_done()) return self->onRead(ec, n);
                              self->stream_.expires_after(seconds(self->shared_.settings.http_timeout_s));
                              http::async_read(self->stream_, self->buffer_, *self->parser_,
                                               beast::bind_front_handler(&HttpSession::onRead, self));
                            });
  }

  /// The Host and Origin rules (access.hpp); an error to send when the request may not be served.
  std::optional<ApiError> refused(const http::request<http::string_body>& req) const {
    const auto host = req.find(http::field::host);
    const AccessPolicy& access = *shared_.access;
    const std::string_view host_value = host == req.end() ? std::string_view() : view(host->value());
    if (!access.hostAllowed(host_value, host != req.end(), req.version()))
      return ApiError{403, "host_not_allowed",
                      "the Host header names no address of this server (DNS rebinding?); a reverse proxy's name "
                      "needs --allow-host NAME",
                      "Host"};
    const auto origin = req.find(http::field::origin);
    if (!access.originAllowed(origin == req.end() ? std::string_view() : view(origin->value()), origin != req.end(),
                              host_value))
      return ApiError{403, "origin_not_allowed",
                      "requests from pages of other origins are refused; allow one with --allow-origin URL",
                      "Origin"};
    return std::nullopt;
  }

  void onRead(boost::system::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream) return shutdown();
    if (ec == http::error::body_limit)
      return sendError(413, "body_too_large", "the body exceeds " + std::to_string(kMaxBodyBytes) + " bytes", true);
    if (ec == http::error::header_limit)
      return sendError(431, "headers_too_large", "the request headers exceed 16 KiB", true);
    if (ec && ec.category() == http::make_error_code(http::error::bad_version).category())  // other parse errors
      return sendError(400, "bad_request", "malformed HTTP request: " + ec.message(), true);
    if (ec) return;  // timeout, reset: nothing to answer
    ++shared_.stats.http_requests;

    http::request<http::string_body>& req = parser_->get();
    const std::string target(req.target());
    if (websocket::is_upgrade(req) && targetPath(target) == "/foxglove") {
      // the Origin/Host rules first: nothing is upgraded for a foreign page or a rebound name
      if (auto e = refused(req)) return sendError(e->status, e->code, e->message, true, e->field);
      const std::string_view protocol = foxglove::chooseSubprotocol(view(req[http::field::sec_websocket_protocol]));
      if (protocol.empty())
        return sendError(400, "unsupported_subprotocol",
                         "the Foxglove WebSocket needs the subprotocol foxglove.websocket.v1 or foxglove.sdk.v1", true,
                         "Sec-WebSocket-Protocol");
      const bool authorized = shared_.api.authorized(std::string(req[http::field::authorization]));
      upgraded_ = true;
      --shared_.connections;
      auto fox =
          std::make_shared<FoxgloveSession>(stream_.release_socket(), shared_, authorized, std::string(protocol));
      fox->accept(parser_->release());
      return;
    }
    if (websocket::is_upgrade(req)) {
      if (targetPath(target) != "/ws")
        return sendError(404, "not_found", "WebSocket upgrades go to /ws or /foxglove", false);
      double rate = kDefaultRateHz;
      for (const char* key : {"rate_hz", "rate"}) {
        if (auto value = queryValue(target, key)) {
          const nlohmann::json number = nlohmann::json::parse(*value, nullptr, false);
          Parsed<double> parsed = parseRate(number.is_discarded() ? nlohmann::json(*value) : number, key);
          if (!ok(parsed)) {
            const ApiError& e = std::get<ApiError>(parsed);
            return sendError(e.status, e.code, e.message, false, e.field);
          }
          rate = std::get<double>(parsed);
        }
      }
      // nothing is upgraded for a foreign page or a rebound name (cross-site WebSocket hijacking)
      if (auto e = refused(req)) return sendError(e->status, e->code, e->message, true, e->field);
      const bool authorized = shared_.api.authorized(std::string(req[http::field::authorization]));
      upgraded_ = true;
      --shared_.connections;
      auto ws = std::make_shared<WsSession>(stream_.release_socket(), shared_, authorized, rate);
      ws->accept(parser_->release());
      return;
    }

    if (auto e = refused(req)) return sendError(e->status, e->code, e->message, true, e->field);
    const auto origin = req.find(http::field::origin);
    cors_ = origin == req.end() ? decltype(cors_){} : shared_.access->corsHeaders(view(origin->value()));
    if (req.method() == http::verb::options && origin != req.end() &&
        req.find(http::field::access_control_request_method) != req.end()) {
      // a CORS preflight: only an allowed foreign origin gets here with headers to answer
      keep_alive_ = req.keep_alive();
      version_ = req.version();
      HttpReply pre;
      pre.status = cors_.empty() ? 403 : 204;
      if (!cors_.empty()) {
        pre.content_type = "text/plain";
        pre.headers = {{"Access-Control-Allow-Methods", "GET, POST"},
                       {"Access-Control-Allow-Headers", "Authorization, Content-Type"},
                       {"Access-Control-Max-Age", "600"}};
      } else {
        pre = Api::error({403, "origin_not_allowed", "this origin may not make cross-origin requests", "Origin"});
      }
      return send(std::move(pre));
    }

    HttpRequest r;
    r.method = std::string(req.method_string());
    r.target = target;
    r.body = std::move(req.body());
    r.authorization = std::string(req[http::field::authorization]);
    r.content_type = std::string(req[http::field::content_type]);
    keep_alive_ = req.keep_alive();
    version_ = req.version();
    // the reply holds the session: nothing else does while the request is being answered (the simulation
    // thread answers every command it takes, also when it stops)
    net::any_io_executor executor = stream_.get_executor();
    shared_.api.handle(r, [self = shared_from_this(), executor](HttpReply reply) {
      net::post(executor, [self, reply = std::make_shared<HttpReply>(std::move(reply))]() mutable {
        self->send(std::move(*reply));
      });
    });
  }

  void sendError(int status, const std::string& code, const std::string& message, bool close,
                 const std::string& field = "") {
    if (close) keep_alive_ = false;
    version_ = 11;
    send(Api::error({status, code, message, field}));
  }

  void send(HttpReply reply) {
    reply.headers.insert(reply.headers.end(), cors_.begin(), cors_.end());
    if (reply.stream) return sendStream(std::move(reply));
    if (!reply.file_path.empty()) return sendFile(std::move(reply));
    auto res = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(reply.status), version_);
    res->set(http::field::server, "jetsim");
    res->set(http::field::content_type, reply.content_type);
    res->set(http::field::cache_control, "no-store");
    for (const auto& [name, value] : reply.headers) res->set(name, value);
    res->keep_alive(keep_alive_);
    res->body() = std::move(reply.body);
    res->prepare_payload();
    stream_.expires_after(seconds(shared_.settings.http_timeout_s));
    http::async_write(stream_, *res, [self = shared_from_this(), res](boost::system::error_code ec, std::size_t) {
      self->onWrite(ec);
    });
  }

  void onWrite(boost::system::error_code ec) {
    if (ec) return;
    if (!keep_alive_) return drainAndClose();
    readRequest();
  }

  // An endless body: the connection becomes a StreamSession (it is not used for further requests).
  void sendStream(HttpReply reply) {
    std::string header = std::string(version_ == 10 ? "HTTP/1.0 " : "HTTP/1.1 ") + std::to_string(reply.status) +
                         " OK\r\nServer: jetsim\r\nContent-Type: " + reply.content_type +
                         "\r\nCache-Control: no-store\r\nPragma: no-cache\r\nConnection: close\r\n";
    for (const auto& [name, value] : reply.headers) header += name + ": " + value + "\r\n";
    header += "\r\n";
    upgraded_ = true;
    --shared_.connections;
    auto session = std::make_shared<StreamSession>(stream_.release_socket(), shared_, std::move(reply.stream));
    session->start(std::move(header));
  }

  // A file in 64 KiB pieces: header first, then buffer_body chunks until `remaining` is 0.
  void sendFile(HttpReply reply) {
    file_ = std::fopen(reply.file_path.c_str(), "rb");
    if (!file_) {
      reply.file_path.clear();
      return send(Api::error({404, "not_found", "the file cannot be read", ""}));
    }
    remaining_ = reply.file_bytes;
    file_res_ = std::make_unique<http::response<http::buffer_body>>(static_cast<http::status>(reply.status), version_);
    file_res_->set(http::field::server, "jetsim");
    file_res_->set(http::field::content_type, reply.content_type);
    file_res_->set(http::field::cache_control, "no-store");
    for (const auto& [name, value] : reply.headers) file_res_->set(name, value);
    file_res_->keep_alive(keep_alive_);
    file_res_->content_length(remaining_);
    file_res_->body().data = nullptr;
    file_res_->body().more = true;
    file_sr_ = std::make_unique<http::response_serializer<http::buffer_body>>(*file_res_);
    stream_.expires_after(seconds(shared_.settings.http_timeout_s));
    http::async_write_header(stream_, *file_sr_,
                             [self = shared_from_this()](boost::system::error_code ec, std::size_t) {
                               if (ec) return;
                               self->writeChunk();
                             });
  }

  void writeChunk() {
    const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(remaining_, chunk_.size()));
    const std::size_t n = want > 0 ? std::fread(chunk_.data(), 1, want, file_) : 0;
    if (n < want) return;  // the file shrank under us: the connection ends short (content-length says so)
    remaining_ -= n;
    file_res_->body().data = n > 0 ? chunk_.data() : nullptr;
    file_res_->body().size = n;
    file_res_->body().more = remaining_ > 0;
    stream_.expires_after(seconds(shared_.settings.http_timeout_s));
    http::async_write(stream_, *file_sr_, [self = shared_from_this()](boost::system::error_code ec, std::size_t) {
      if (ec == http::error::need_buffer) ec = {};
      if (ec) return;
      if (!self->file_sr_->is_done()) return self->writeChunk();
      std::fclose(self->file_);
      self->file_ = nullptr;
      self->file_sr_.reset();
      self->file_res_.reset();
      self->onWrite({});
    });
  }

  void shutdown() {
    boost::system::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  /// Half-closes, then reads and discards what the client still sends (for a while) so that the reply is
  /// not lost to a reset when unread request bytes remain (413 after a large body).
  void drainAndClose() {
    shutdown();
    stream_.expires_after(std::chrono::seconds(2));
    drain_ = std::make_unique<std::array<char, 16384>>();
    drainSome();
  }
  void drainSome() {
    stream_.async_read_some(net::buffer(*drain_),
                            [self = shared_from_this()](boost::system::error_code ec, std::size_t n) {
                              self->drained_ += n;
                              if (ec || self->drained_ > (4u << 20)) {
                                boost::system::error_code ignored;
                                self->stream_.socket().close(ignored);
                                return;
                              }
                              self->drainSome();
                            });
  }

  beast::tcp_stream stream_;
  Shared& shared_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool keep_alive_ = true, upgraded_ = false;
  unsigned version_ = 11;
  std::vector<std::pair<std::string, std::string>> cors_;  ///< CORS headers of the current request's answer
  std::FILE* file_ = nullptr;
  std::uint64_t remaining_ = 0;
  std::unique_ptr<http::response<http::buffer_body>> file_res_;
  std::unique_ptr<http::response_serializer<http::buffer_body>> file_sr_;
  std::array<char, 65536> chunk_{};
  std::unique_ptr<std::array<char, 16384>> drain_;
  std::size_t drained_ = 0;
};

}  // namespace

// ---- Server -------------------------------------------------------------------------------------------

struct Server::Impl {
  Shared shared;
  std::atomic<bool> notify_pending{false};
  std::uint64_t event_cursor = 0;
  FoxglovePublisher foxglove;
  std::thread thread;
  bool started = false, stopped = false;
  // declared last: destroyed first, while `shared` (the registry the sessions update) still exists
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  net::steady_timer housekeeping{ioc};

  Impl(Api& api, TelemetryHub& hub, ServerSettings settings) : shared(api, hub, std::move(settings)) {}

  void accept() {
    acceptor.async_accept([this](boost::system::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted) return;
      if (!ec) {
        if (shared.connections >= shared.settings.max_connections) {
          if (shared.rejecting < 64) {
            std::make_shared<RejectSession>(std::move(socket), shared)->start();
          } else {
            boost::system::error_code ignored;
            socket.close(ignored);
          }
        } else {
          std::make_shared<HttpSession>(std::move(socket), shared)->start();
        }
      }
      accept();
    });
  }

  /// New frame and/or events: fan them out (runs on the io thread).
  void broadcast() {
    notify_pending = false;
    const auto events = shared.hub.eventsSince(event_cursor);
    const Clock::time_point now = Clock::now();
    std::shared_ptr<const std::string> frame;
    std::uint64_t seq = 0;
    bool frame_loaded = false;
    for (auto it = shared.ws_sessions.begin(); it != shared.ws_sessions.end();) {
      auto session = it->second.lock();
      ++it;
      if (!session) continue;
      for (const auto& e : events) session->sendCritical(e);
      if (session->due(now)) {
        if (!frame_loaded) {
          frame = shared.hub.frameText(&seq);
          frame_loaded = true;
        }
        if (frame) session->sendFrame(frame, seq);
      }
    }
    if (!shared.fox_sessions.empty()) broadcastFoxglove(events, now);
  }

  /// Events to the /events subscribers; the latest frame's channels to each client that is due.
  void broadcastFoxglove(const std::vector<std::shared_ptr<const std::string>>& events, Clock::time_point now) {
    std::vector<std::shared_ptr<FoxgloveSession>> sessions;
    for (auto& [ptr, weak] : shared.fox_sessions)
      if (auto s = weak.lock()) sessions.push_back(std::move(s));
    bool loaded = false, have_frame = false;
    auto load = [&] {
      if (!loaded) have_frame = foxglove.load(shared.hub);
      loaded = true;
      return have_frame;
    };
    for (const auto& text : events) {
      std::shared_ptr<const std::string> payload;
      std::uint64_t ts = 0;
      for (auto& s : sessions) {
        const auto sub = s->state().subscription(telemetry::Channel::Events);
        if (!sub) continue;
        if (!payload) {
          payload = foxglove.event(*text);
          if (!payload) break;
          ts = foxglove::eventTimeNs(*payload, load() ? foxglove.timestampNs() : 0);
        }
        s->sendData(*sub, ts, payload, false);
      }
    }
    for (auto& s : sessions) {
      if (!s->state().subscribedToFrames() || !s->due(now) || !load()) continue;
      if (s->lastSeq() == foxglove.meta().seq) continue;  // nothing new (paused, finished)
      try {
        for (telemetry::Channel c : {telemetry::Channel::Telemetry, telemetry::Channel::Tf, telemetry::Channel::Scene})
          if (const auto sub = s->state().subscription(c))
            s->sendData(*sub, foxglove.timestampNs(), foxglove.payload(c), true);
      } catch (const std::exception& e) {  // an encoder's input error: say so, never crash the io thread
        s->sendMessage({false, foxglove::status(foxglove::Level::Error, e.what())});
      }
      s->frameSent(foxglove.meta().seq);
    }
  }

  void reapStreamThreads() {
    auto& threads = shared.stream_threads;
    for (auto it = threads.begin(); it != threads.end();) {
      if (it->state->exited) {
        it->thread.join();
        it = threads.erase(it);
      } else {
        ++it;
      }
    }
  }

  void tickHousekeeping() {
    housekeeping.expires_after(std::chrono::milliseconds(100));
    housekeeping.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      const Clock::time_point now = Clock::now();
      for (auto& [ptr, weak] : shared.ws_sessions)
        if (auto s = weak.lock()) s->checkStall(now);
      for (auto& [ptr, weak] : shared.fox_sessions)
        if (auto s = weak.lock()) s->checkStall(now);
      for (auto& [ptr, weak] : shared.stream_sessions)
        if (auto s = weak.lock()) s->checkStall(now);
      reapStreamThreads();
      shared.stats.ws_clients = static_cast<long>(shared.ws_sessions.size());
      shared.stats.mjpeg_parts_skipped = shared.mjpeg_skipped.load();
      shared.api.setNetworkStats(shared.stats);
      tickHousekeeping();
    });
  }
};

Server::Server(Api& api, TelemetryHub& hub, ServerSettings settings)
    : impl_(std::make_unique<Impl>(api, hub, std::move(settings))) {
  const ServerSettings& s = impl_->shared.settings;
  boost::system::error_code ec;
  const std::string host = s.bind == "localhost" ? "127.0.0.1" : s.bind;
  const net::ip::address address = net::ip::make_address(host, ec);
  if (ec) throwInputError("--bind " + s.bind, "not an IP address");
  const tcp::endpoint endpoint(address, s.port);
  impl_->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(endpoint, ec);
  if (!ec) impl_->acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throwInputError(s.bind + ":" + std::to_string(s.port), "cannot listen: " + ec.message());
  impl_->shared.access = std::make_unique<AccessPolicy>(s.bind, port(), s.access);
  impl_->event_cursor = hub.eventSeq();
  impl_->shared.fox_session_id = std::to_string(unixMicros());
  Impl* impl = impl_.get();
  hub.setListener([impl] {
    if (!impl->notify_pending.exchange(true)) net::post(impl->ioc, [impl] { impl->broadcast(); });
  });
}

Server::~Server() {
  stop();
}

unsigned short Server::port() const {
  boost::system::error_code ec;
  return impl_->acceptor.local_endpoint(ec).port();
}

void Server::start() {
  if (impl_->started) return;
  impl_->started = true;
  impl_->accept();
  impl_->tickHousekeeping();
  impl_->thread = std::thread([impl = impl_.get()] { impl->ioc.run(); });
}

void Server::stop() {
  if (impl_->stopped) return;
  impl_->stopped = true;
  impl_->shared.hub.setListener(nullptr);
  if (impl_->started) {
    net::post(impl_->ioc, [impl = impl_.get()] {
      boost::system::error_code ec;
      impl->acceptor.close(ec);
      impl->housekeeping.cancel();
      for (auto& [ptr, weak] : impl->shared.ws_sessions)
        if (auto s = weak.lock()) s->hardClose();
      for (auto& [ptr, weak] : impl->shared.fox_sessions)
        if (auto s = weak.lock()) s->hardClose();
      for (auto& [ptr, weak] : impl->shared.stream_sessions)
        if (auto s = weak.lock()) s->close();
      impl->ioc.stop();
    });
    impl_->thread.join();
    // the io thread is gone: the part threads' posts are never run; each returns within one next() wait
    for (StreamThread& t : impl_->shared.stream_threads) t.state->stop = true;
    for (StreamThread& t : impl_->shared.stream_threads) t.thread.join();
    impl_->shared.stream_threads.clear();
  }
}

}  // namespace jetsim::service
